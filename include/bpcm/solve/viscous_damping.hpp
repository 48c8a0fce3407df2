#pragma once
/// \file
/// Viscous normal contact damping from a restitution coefficient e (docs/theory.md §3.5): a dashpot
/// on every contact's normal direction with the damping ratio ζ = −ln e/√(π² + ln² e), which
/// makes a linear-spring impact rebound with e. It does not damp the degrees of freedom directly
/// (damp() returns the force unchanged), so free flight and sliding are not slowed.
///
/// The continuous coefficient is c₀ = 2ζ√(k m*). The leap-frog sees a dashpot through the
/// half-step velocity v^{n−½} = (x^n − x^{n−1})/Δt, a backward difference; it equals the centred
/// difference (x^{n+1} − x^{n−1})/(2Δt) minus Δt/2 times the acceleration, so a lagged dashpot c
/// acts like a centred (second-order) one on a body whose mass is lowered by cΔt/2, whose damping
/// ratio is too large by about ζωΔt/2 (−0.8 % on e = 0.3 at t_c/100). The coefficient is chosen so
/// that this equivalent centred oscillator has exactly the damping ratio ζ:
///
///   c = c₀ (√(1 + x²/4) − x/2),   x = ζ ω Δt,   ω = √(k/m*),
///
/// the positive root of c² = 4ζ² k (m* − cΔt/2); it tends to c₀ as Δt → 0.
/// Models `bpcm::contact_damping_policy`.

#include <cmath>
#include <numbers>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"

namespace bpcm {

struct viscous_normal_damping {
  double restitution = 1.0;
  double zeta = 0.0;  ///< fraction of critical damping

  explicit viscous_normal_damping(double e) : restitution(e) {
    require(std::isfinite(e) && e > 0.0 && e <= 1.0,
            "viscous_normal_damping: the restitution coefficient must be in (0, 1], got ", e);
    const double l = std::log(e);
    zeta = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  }
  double damp(double force, double /*velocity*/) const { return force; }
  double normal_dashpot(double kn, double reduced_mass, double dt) const {
    const double omega = std::sqrt(kn / reduced_mass);
    const double c0 = 2.0 * zeta * omega * reduced_mass;
    const double x = dt > 0.0 ? zeta * omega * dt : 0.0;
    return c0 * (std::sqrt(1.0 + 0.25 * x * x) - 0.5 * x);
  }
};

static_assert(contact_damping_policy<viscous_normal_damping>);

}  // namespace bpcm
