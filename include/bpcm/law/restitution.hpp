#pragma once
/// \file
/// Normal contact damping from a coefficient of restitution e (docs/theory.md §3.5), shared by
/// the contact laws (a contact property) and by the `viscous_normal_damping` policy
/// (law/viscous_damping.hpp), so that the formula exists once.
///
/// A linear spring k with a dashpot c₀ = 2ζ√(k m*) between bodies of reduced mass m* rebounds
/// with e = exp(−πζ/√(1 − ζ²)), hence ζ = −ln e/√(π² + ln² e) (§3.5; Chung & Ooi 2011, test 3).
///
/// The leap-frog sees a dashpot through the half-step velocity v^{n−½} = (x^n − x^{n−1})/Δt, a
/// backward difference; it equals the centred difference (x^{n+1} − x^{n−1})/(2Δt) minus Δt/2
/// times the acceleration, so a lagged dashpot c acts like a centred (second-order) one on a body
/// whose mass is lowered by cΔt/2, whose damping ratio is too large by about ζωΔt/2 (−0.8 % on
/// e = 0.3 at t_c/100). The coefficient is chosen so that this equivalent centred oscillator has
/// exactly the damping ratio ζ:
///
///   c = c₀ (√(1 + x²/4) − x/2),   x = ζ ω Δt,   ω = √(k/m*),
///
/// the positive root of c² = 4ζ² k (m* − cΔt/2); it tends to c₀ as Δt → 0.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bpcm/core/error.hpp"

namespace bpcm {

/// The damping ratio ζ = −ln e/√(π² + ln² e) of restitution e ∈ (0, 1] (0 for e = 1); `what`
/// names the entity in the error for an e outside (0, 1].
inline double restitution_damping_ratio(double e, const char* what = "restitution") {
  require(std::isfinite(e) && e > 0.0 && e <= 1.0, what,
          ": the restitution coefficient must be in (0, 1], got ", e);
  if (e == 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

/// Restitution of a contact between two materials of restitution ea and eb: the smaller one.
/// The same rule as the strengths of a mixed contact (the weaker material governs), and the one
/// under which a restitution given to one material only (the other left at the lossless
/// default 1) acts as given, which a mean would halve.
inline double pair_restitution(double ea, double eb) {
  return std::min(ea, eb);
}

/// The lag-corrected dashpot coefficient c (N·s/m) of damping ratio ζ on a spring k (N/m)
/// between bodies of reduced mass m* (kg), for a leap-frog step dt (see the file comment);
/// 0 when ζ = 0 or when m* is not a positive finite mass (both bodies immovable).
inline double lagged_dashpot(double zeta, double k, double reduced_mass, double dt) {
  if (!(zeta > 0.0) || !(k > 0.0) || !(reduced_mass > 0.0) || !std::isfinite(reduced_mass))
    return 0.0;
  const double omega = std::sqrt(k / reduced_mass);
  const double c0 = 2.0 * zeta * omega * reduced_mass;
  const double x = dt > 0.0 ? zeta * omega * dt : 0.0;
  return c0 * (std::sqrt(1.0 + 0.25 * x * x) - 0.5 * x);
}

/// The share of the normal dashpot a contact takes in this step's kick [t − Δt/2, t + Δt/2]
/// (vn the normal relative velocity v^{n−½}, < 0 closing; δ the overlap). When δ < |v_n|Δt this
/// is the first or the last step of an impact (a step earlier or later the bodies are apart and
/// no contact is seen), and the bodies overlap during Δt/2 + δ/|v_n| of the kicks around it:
/// the share is that over Δt (½ to 3/2), so that the phase of the step grid against the impact
/// does not bias the restitution to first order. Closing, a share above 1 pays for the previous
/// kick, when the bodies already overlapped; opening, it pays in advance for the next one,
/// judged with v^{n−½}. A dashpot that slows the parting can keep the bodies overlapping one
/// step longer; that step then takes what was paid (`credit`, kept in the contact state) off its
/// own share, so no overlap is damped twice: without the credit e = 0.5 at 20 steps per impact
/// measured 0.483 at one phase of the grid in ten, 0.501 at the others. The spring force k δ
/// vanishes at δ = 0 and needs no such correction.
inline double impact_dashpot_share(double overlap, double vn, double dt, double& credit) {
  const double travel = std::abs(vn) * dt;
  const double geometric =
      ((travel > 0.0) & (overlap < travel)) ? 0.5 + std::max(overlap, 0.0) / travel : 1.0;
  const double share = std::max(geometric - credit, 0.0);
  credit = vn > 0.0 ? std::max(share - 1.0, 0.0) : 0.0;
  return share;
}

}  // namespace bpcm
