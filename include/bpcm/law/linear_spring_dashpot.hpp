#pragma once
/// \file
/// Linear spring–dashpot contact with shear history, the law of LAMMPS `pair gran/hooke/history`
/// (kn, kt, γn, γt, μ), so that runs can be compared one to one with LAMMPS and LIGGGHTS:
///
///   F_n = k_n δ − s m* γ_n v_n                     (total normal force, may pull at the end)
///   ξ  ← ξ projected on the current contact plane, then ξ += v_t Δt   (shear history)
///   F_t = −(k_t ξ + m* γ_t v_t),  |F_t| ≤ μ max(F_n, 0)
///
/// When the Coulomb limit is hit, ξ is rescaled so that the spring and dashpot give exactly the
/// limited force (as LAMMPS does). γn, γt are in 1/s; m* is the reduced mass.
///
/// Two details differ from LAMMPS' defaults, both for the physics (docs/conventions.md):
/// - The Coulomb limit takes the normal force where it presses, max(F_n, 0). LAMMPS takes |F_n|,
///   so the pull of the normal dashpot at the end of an impact, with no surfaces pressed
///   together, still made friction. `params::limit_damping` (LAMMPS' keyword of that name)
///   further clips F_n itself at 0, so a contact never pulls; the restitution is then no longer
///   the e of the dashpot.
/// - s scales the normal dashpot at the first and the last step of an impact by the time the
///   bodies overlap during the kicks around it (½ to 3/2, as the brittle law does), with a
///   credit for what a last step paid in advance when the bodies overlap one step longer, so
///   that where the step grid falls against the impact does not bias the restitution to first
///   order: without them the measured e of a 20-step impact spread by 3.6 % over that phase,
///   with them by 0.6 %.
///
/// Restitution. Instead of (or besides) γn, a coefficient of restitution e ∈ (0, 1] may be given
/// (the sixth constructor argument): it adds the lag-corrected dashpot c_n of the damping ratio
/// ζ = −ln e/√(π² + ln² e) on k_n and m* (law/restitution.hpp, docs/theory.md §3.5), which makes
/// a normal impact rebound with e at any step, where m* γn with the LAMMPS γn = 2ζ√(k_n/m*)
/// would be exact only as Δt → 0.
///
/// The law models `bpcm::contact_law`; it has no bonds.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "bpcm/core/error.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/restitution.hpp"

namespace bpcm {

struct linear_spring_dashpot {
  struct params {
    double kn = 0.0;       ///< normal stiffness (N/m)
    double kt = 0.0;       ///< tangential stiffness (N/m)
    double gamma_n = 0.0;  ///< normal damping (1/s)
    double gamma_t = 0.0;  ///< tangential damping (1/s)
    double mu = 0.0;       ///< Coulomb friction coefficient
    double zeta = 0.0;     ///< damping ratio of the restitution e (0 for e = 1)
    /// LAMMPS' `limit_damping`: the total normal force never pulls (F_n ← max(F_n, 0)).
    bool limit_damping = false;

    params() = default;
    /// `e`: coefficient of restitution of the extra restitution dashpot (1: none).
    params(double kn_, double kt_, double gn, double gt, double mu_, double e = 1.0)
        : kn(kn_),
          kt(kt_),
          gamma_n(gn),
          gamma_t(gt),
          mu(mu_),
          zeta(restitution_damping_ratio(e, "linear_spring_dashpot")) {
      require(std::isfinite(kn) && kn > 0.0, "linear_spring_dashpot: kn must be positive, got ",
              kn);
      require(std::isfinite(kt) && kt >= 0.0, "linear_spring_dashpot: kt must be >= 0, got ", kt);
      require(gamma_n >= 0.0 && gamma_t >= 0.0,
              "linear_spring_dashpot: damping must be >= 0, got gamma_n ", gamma_n, " gamma_t ",
              gamma_t);
      require(mu >= 0.0, "linear_spring_dashpot: friction coefficient must be >= 0, got ", mu);
    }
  };

  template <int D>
  struct state {
    vec<D> shear = vec<D>::Zero();  ///< accumulated tangential displacement ξ
    double credit = 0.0;  ///< dashpot share paid in advance for the next kick (spring_dashpot)
  };

  template <int D>
  static contact_stiffness stiffness(const params& p, const contact_kinematics<D>&) {
    return {p.kn, p.kt};
  }

  /// The state when the two bodies swap roles: the shear history ξ, the tangential displacement
  /// of body 2 relative to body 1, changes sign (solve/spatial_sort.hpp).
  template <int D>
  static void mirror(state<D>& s) {
    s.shear = -s.shear;
  }

  /// The restitution dashpot c_n (N·s/m) of the contact k: ζ on k_n and m*, 0 for e = 1. The
  /// batched pair kernel adds it to the lanes' cn (solve/pair_kernel.hpp); force() adds it itself.
  template <int D>
  static double restitution_dashpot(const params& p, const contact_kinematics<D>& k) {
    return p.zeta > 0.0 ? lagged_dashpot(p.zeta, p.kn, k.reduced_mass, k.dt) : 0.0;
  }

  /// The law on plain numbers, shared by the scalar `force` and the SIMD lanes: unit normal n,
  /// relative velocity u of body 2 at the contact point, overlap δ, reduced mass m, extra
  /// normal dashpot cn, step dt; updates the shear history ξ, writes the force on body 2 and
  /// returns its normal part.
  template <int D>
  static double spring_dashpot(double kn, double kt, double gamma_n, double gamma_t, double mu,
                               double fn_floor, const double (&n)[D], const double (&u)[D],
                               double overlap, double m, double cn, double dt, double (&shear)[D],
                               double& credit, double (&f)[D]) {
    double vn = 0.0, sn = 0.0;
    for (int a = 0; a < D; ++a) {
      vn += u[a] * n[a];
      sn += shear[a] * n[a];
    }
    // The dashpot's share at the first and last step of an impact (law/restitution.hpp).
    const double share = impact_dashpot_share(overlap, vn, dt, credit);
    const double fn = std::max(kn * overlap - (m * gamma_n + cn) * share * vn, fn_floor);
    double vt[D], ft[D], ft2 = 0.0, shear2 = 0.0;
    for (int a = 0; a < D; ++a) {
      vt[a] = u[a] - vn * n[a];
      shear[a] = (shear[a] - sn * n[a]) + vt[a] * dt;  // ξ onto the contact plane, += v_t Δt
      ft[a] = -(kt * shear[a] + m * gamma_t * vt[a]);
      ft2 += ft[a] * ft[a];
      shear2 += shear[a] * shear[a];
    }
    // Coulomb limit without branches: whether a contact slides is close to random from one
    // contact to the next, so both outcomes are computed and selected (and the same code serves
    // SIMD lanes). Sliding with a shear spring rescales ξ so that spring and dashpot give
    // exactly the limited force (as LAMMPS); sliding without one (ξ = 0 or kt = 0) drops F_t.
    const double limit = mu * std::max(fn, 0.0);
    const double ft_mag = std::sqrt(ft2);
    const bool slides = ft_mag > limit;
    const bool rescale = slides & (shear2 > 0.0) & (kt > 0.0);
    // ft_mag > limit >= 0 when sliding; the floor only keeps the unused quotient finite.
    const double ratio = limit / std::max(ft_mag, std::numeric_limits<double>::min());
    const double ft_scale = slides ? (rescale ? ratio : 0.0) : 1.0;
    const double damp_per_kt = m * gamma_t / (kt > 0.0 ? kt : 1.0);
    for (int a = 0; a < D; ++a) {
      const double damp = damp_per_kt * vt[a];
      shear[a] = rescale ? ratio * (shear[a] + damp) - damp : shear[a];
      f[a] = fn * n[a] + ft_scale * ft[a];
    }
    return fn;
  }

  /// The least total normal force: 0 with limit_damping, else none.
  static double normal_floor(const params& p) {
    return p.limit_damping ? 0.0 : -std::numeric_limits<double>::infinity();
  }

  template <int D>
  static contact_force<D> force(const params& p, state<D>& s, const contact_kinematics<D>& k) {
    const double inv_dt = k.dt > 0.0 ? 1.0 / k.dt : 0.0;
    double n[D], u[D], shear[D], f[D];
    for (int a = 0; a < D; ++a) {
      n[a] = k.normal[a];
      u[a] = k.du[a] * inv_dt;
      shear[a] = s.shear[a];
    }
    contact_force<D> out;
    // Formed only for e < 1, so that e = 1 computes exactly what it did before.
    const double cn =
        p.zeta > 0.0 ? k.normal_dashpot + restitution_dashpot<D>(p, k) : k.normal_dashpot;
    out.normal = spring_dashpot<D>(p.kn, p.kt, p.gamma_n, p.gamma_t, p.mu, normal_floor(p), n, u,
                                   k.overlap, k.reduced_mass, cn, k.dt, shear, s.credit, f);
    for (int a = 0; a < D; ++a) {
      s.shear[a] = shear[a];
      out.force[a] = f[a];
    }
    out.stiffness = {p.kn, p.kt};
    return out;
  }

  // ---- batched form (law/contact_batch.hpp) ----

  template <int D, std::size_t N>
  struct lanes {
    using lane_array = std::array<double, N>;
    alignas(64) lane_array kn, kt, gamma_n, gamma_t, mu, fn_floor;
    alignas(64) lane_array shear[D];
    alignas(64) lane_array credit;
  };

  template <int D, std::size_t N>
  static void load(lanes<D, N>& l, std::size_t i, const params& p, const state<D>& s) {
    l.kn[i] = p.kn;
    l.kt[i] = p.kt;
    l.gamma_n[i] = p.gamma_n;
    l.gamma_t[i] = p.gamma_t;
    l.mu[i] = p.mu;
    l.fn_floor[i] = normal_floor(p);
    for (int a = 0; a < D; ++a) l.shear[a][i] = s.shear[a];
    l.credit[i] = s.credit;
  }

  template <int D, std::size_t N>
  static void store(const lanes<D, N>& l, std::size_t i, state<D>& s, contact_force<D>& f) {
    for (int a = 0; a < D; ++a) s.shear[a] = l.shear[a][i];
    s.credit = l.credit[i];
    f.stiffness = {l.kn[i], l.kt[i]};
  }

  template <int D, std::size_t N>
  static double force_lane(lanes<D, N>& l, std::size_t i, const double (&n)[D],
                           const double (&u)[D], double overlap, double m, double cn, double dt,
                           double (&f)[D]) {
    double shear[D];
    for (int a = 0; a < D; ++a) shear[a] = l.shear[a][i];
    const double fn =
        spring_dashpot<D>(l.kn[i], l.kt[i], l.gamma_n[i], l.gamma_t[i], l.mu[i], l.fn_floor[i], n,
                          u, overlap, m, cn, dt, shear, l.credit[i], f);
    for (int a = 0; a < D; ++a) l.shear[a][i] = shear[a];
    return fn;
  }
};

}  // namespace bpcm
