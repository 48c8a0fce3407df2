#pragma once
/// \file
/// Linear spring–dashpot contact with shear history, the law of LAMMPS `pair gran/hooke/history`
/// (kn, kt, γn, γt, μ), so that runs can be compared one to one with LAMMPS and LIGGGHTS:
///
///   F_n = k_n δ − m* γ_n v_n                       (total normal force, may pull at the end)
///   ξ  ← ξ projected on the current contact plane, then ξ += v_t Δt   (shear history)
///   F_t = −(k_t ξ + m* γ_t v_t),  |F_t| ≤ μ |F_n|
///
/// When the Coulomb limit is hit, ξ is rescaled so that the spring and dashpot give exactly the
/// limited force (as LAMMPS does). γn, γt are in 1/s; m* is the reduced mass. The law models
/// `bpcm::contact_law`; it has no bonds.

#include <cmath>

#include "bpcm/core/error.hpp"
#include "bpcm/law/contact_kinematics.hpp"

namespace bpcm {

struct linear_spring_dashpot {
  struct params {
    double kn = 0.0;       ///< normal stiffness (N/m)
    double kt = 0.0;       ///< tangential stiffness (N/m)
    double gamma_n = 0.0;  ///< normal damping (1/s)
    double gamma_t = 0.0;  ///< tangential damping (1/s)
    double mu = 0.0;       ///< Coulomb friction coefficient

    params() = default;
    params(double kn_, double kt_, double gn, double gt, double mu_)
        : kn(kn_), kt(kt_), gamma_n(gn), gamma_t(gt), mu(mu_) {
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
  };

  template <int D>
  static contact_stiffness stiffness(const params& p, const contact_kinematics<D>&) {
    return {p.kn, p.kt};
  }

  template <int D>
  static contact_force<D> force(const params& p, state<D>& s, const contact_kinematics<D>& k) {
    const vec<D>& n = k.normal;
    const double inv_dt = k.dt > 0.0 ? 1.0 / k.dt : 0.0;
    const double vn = k.du.dot(n) * inv_dt;
    const vec<D> vt = (k.du - k.du.dot(n) * n) * inv_dt;
    const double m = k.reduced_mass;
    const double fn = p.kn * k.overlap - (m * p.gamma_n + k.normal_dashpot) * vn;
    s.shear -= s.shear.dot(n) * n;
    s.shear += vt * k.dt;
    vec<D> ft = -(p.kt * s.shear + m * p.gamma_t * vt);
    // Coulomb limit without branches: whether a contact slides is close to random from one
    // contact to the next, so a branch here is mispredicted often; both outcomes are computed
    // and selected. Sliding with a shear spring rescales ξ so that spring and dashpot give
    // exactly the limited force (as LAMMPS); sliding without one (ξ = 0 or kt = 0) drops F_t.
    const double limit = p.mu * std::abs(fn);
    const double ft_mag = ft.norm();
    const bool slides = ft_mag > limit;
    const bool rescale = slides & (s.shear.squaredNorm() > 0.0) & (p.kt > 0.0);
    const double ratio = limit / (slides ? ft_mag : 1.0);  // ft_mag > limit ≥ 0 when sliding
    const double ft_scale = slides ? (rescale ? ratio : 0.0) : 1.0;
    const vec<D> damp = m * p.gamma_t * vt / (p.kt > 0.0 ? p.kt : 1.0);
    const vec<D> shear_limited = ratio * (s.shear + damp) - damp;
    for (int a = 0; a < D; ++a) s.shear[a] = rescale ? shear_limited[a] : s.shear[a];
    ft *= ft_scale;
    contact_force<D> out;
    out.normal = fn;
    out.force = fn * n + ft;
    out.stiffness = {p.kn, p.kt};
    return out;
  }
};

}  // namespace bpcm
