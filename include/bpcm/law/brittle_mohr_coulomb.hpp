#pragma once
/// \file
/// The paper's contact law for particle–particle and particle–block contacts: linear springs
/// with incremental forces (Eq. 17), a tensile cutoff (Eq. 19) and a Mohr–Coulomb shear limit
/// τmax = F_n tanφ + C·A_eq (Eqs. 20–21), brittle: once either limit is reached the contact's
/// tensile strength T and cohesion C drop to zero for good, and it is pure Coulomb friction
/// without tension from then on.
///
/// Per step, with n the current normal (body 1 → body 2) and ΔdU the relative incremental
/// displacement at the contact point (contact_kinematics::du):
///  1. the shear force of the last step is rotated into the new contact plane (projected on it
///     and rescaled to its old magnitude), so that a rolling or orbiting contact keeps its
///     tangential load;
///  2. ΔdU is split into the local frame: Δdu_3 = ΔdU·n and the tangential part (Eqs. 15–16);
///  3. F_n ← F_n − K_n Δdu_3, F_s ← F_s − K_t Δdu_s (Eq. 17, F_n positive in compression);
///  4. Eq. 19: if −F_n ≥ T A_eq then F_n = −T A_eq and T = C = 0;
///  5. Eqs. 20–21: if |F_s| ≥ F_n tanφ + C A_eq then F_s is scaled back to that limit and
///     T = C = 0 (the limit uses C of this step, as in Eq. 21).
///
/// First step of a contact. An unbonded contact forms by impact: its normal force is
/// K_n × overlap from the first step it is detected (not 0), so the force does not depend on how
/// deep the particle happened to be when detection first saw it, and F_s starts at 0. A bonded
/// contact (made by bonded_state()) is stress-free in the configuration where it is first
/// evaluated: F_n = F_s = 0 there, whatever the overlap or gap.
///
/// Normal dashpot. A contact of restitution e < 1 (contact_material::restitution, carried as the
/// damping ratio ζ in params) adds −c_n v_n to the normal force, with c_n the lag-corrected
/// coefficient of ζ on this contact's K_n and reduced mass (law/restitution.hpp, docs/theory.md
/// §3.5); a damping policy's dashpot (contact_kinematics::normal_dashpot) adds to it. It is not
/// part of the elastic F_n that Eqs. 19–21 test, and it may pull at the end of an impact (the
/// contact ends at zero overlap), which is what makes the restitution coefficient exact. At the
/// first and last step of an impact it is scaled by the time the bodies overlap around that step
/// (see force()).
///
/// Tangential dashpot (optional). A tangential restitution e_t < 1 adds −c_t v_t to the shear
/// force of a contact that sticks, c_t the lag-corrected coefficient of ζ(e_t) on K_t and m*: a
/// stuck contact's tangential vibration decays instead of ringing forever. It is not part of the
/// elastic F_s that Eq. 20 tests; a contact that slides this step takes none (friction
/// dissipates), and the sum is capped at the Eq. 20 limit.
///
/// Rolling resistance (optional, discs and spheres). With a rolling friction coefficient μ_r > 0
/// the contact carries a couple M_r, the elastic–plastic spring of Iwashita & Oda (1998,
/// J. Eng. Mech. 124:285–292) in the form of Ai, Chen, Rotter & Ooi (2011, Powder Technol.
/// 206:269–282, model C) without its viscous part (LIGGGHTS `rolling_friction epsd2`):
///
///   M_r ← M_r − k_r Δθ_r,   k_r = K_t R_r²,   |M_r| ≤ μ_r R_r F_n,
///
/// Δθ_r = (ω₂ − ω₁)Δt the relative rotation over the step (contact_kinematics::rotation; in 3D
/// its twisting part along n is dropped, and M_r is turned into the new contact plane like F_s),
/// R_r = R₁R₂/(R₁ + R₂) for a pair and R for a particle on a block. Fully mobilised, M_r is a
/// constant torque against rolling: a disc rolling on a flat bed decelerates at
/// μ_r g/(1 + I/(mR²)) (docs/theory.md §3.6). A bond in tension (F_n < 0) carries no couple.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bpcm/core/error.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/law/restitution.hpp"

namespace bpcm {

/// The elastic and strength data of a material as contacts see it.
struct contact_material {
  double young = 0.0;         ///< E (Pa)
  double poisson = 0.25;      ///< ν
  double friction_deg = 0.0;  ///< φ of contacts (degrees)
  double tensile = 0.0;       ///< T0 of bonds (Pa)
  double cohesion = 0.0;      ///< C0 of bonds (Pa)
  /// Coefficient of restitution e ∈ (0, 1] of a normal impact (1: no contact dashpot); a pair
  /// of materials takes the smaller e (pair_restitution, law/restitution.hpp).
  double restitution = 1.0;
  /// Tangential restitution e_t ∈ (0, 1] of a stuck contact's shear spring (1: no tangential
  /// dashpot); a pair takes the smaller.
  double tangential_restitution = 1.0;
  /// Rolling friction coefficient μ_r ≥ 0 of a particle of this material (0: none), the lever
  /// arm of the rolling couple over R_r. A property of the particle's shape: a particle–block
  /// contact takes the particle's, a particle pair the mean of the two.
  double rolling_friction = 0.0;

  double shear_modulus() const { return young / (2.0 * (1.0 + poisson)); }
  void validate(const char* what) const {
    require(std::isfinite(young) && young > 0.0, what, ": Young's modulus must be positive, got ",
            young);
    require(poisson > -1.0 && poisson < 0.5, what, ": Poisson's ratio must be in (-1, 0.5), got ",
            poisson);
    require(friction_deg >= 0.0 && friction_deg < 90.0, what,
            ": friction angle must be in [0, 90) degrees, got ", friction_deg);
    require(tensile >= 0.0 && cohesion >= 0.0, what,
            ": tensile strength and cohesion must be >= 0, got ", tensile, " and ", cohesion);
    require(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0, what,
            ": restitution coefficient must be in (0, 1], got ", restitution);
    require(std::isfinite(tangential_restitution) && tangential_restitution > 0.0 &&
                tangential_restitution <= 1.0,
            what, ": tangential restitution coefficient must be in (0, 1], got ",
            tangential_restitution);
    require(std::isfinite(rolling_friction) && rolling_friction >= 0.0, what,
            ": rolling friction coefficient must be >= 0, got ", rolling_friction);
  }
};

struct brittle_mohr_coulomb {
  struct params {
    double young = 0.0;     ///< E entering Eqs. 24/27
    double shear = 0.0;     ///< G entering Eqs. 24/27
    double tan_phi = 0.0;   ///< tan of the contact friction angle
    double tensile = 0.0;   ///< T0 given to a bond (Pa)
    double cohesion = 0.0;  ///< C0 given to a bond (Pa)
    /// Normal damping ratio ζ of the contact's restitution (0: no dashpot of the law's own).
    double zeta = 0.0;
    /// Tangential damping ratio ζ_t of the tangential restitution (0: no tangential dashpot).
    double zeta_t = 0.0;
    /// Rolling friction coefficient μ_r (0: no rolling couple).
    double rolling = 0.0;
  };

  template <int D>
  struct state {
    double fn = 0.0;             ///< elastic normal force, positive in compression
    vec<D> fs = vec<D>::Zero();  ///< shear force on body 2, in the contact plane
    double tensile = 0.0;        ///< T(t) (Pa); 0 for an unbonded or broken contact
    double cohesion = 0.0;       ///< C(t) (Pa)
    bool started = false;        ///< false until the first evaluation
    double credit = 0.0;         ///< dashpot share paid in advance for the next kick (see force())
    /// Rolling couple M_r on body 2 (body 1 takes −M_r); 0 without rolling friction.
    angular<D> rolling = dimension<D>::zero_angular();
  };

  /// Parameters from one material (both bodies of the same material).
  static params from(const contact_material& m) {
    m.validate("contact material");
    params p;
    p.young = m.young;
    p.shear = m.shear_modulus();
    p.tan_phi = std::tan(m.friction_deg * std::numbers::pi / 180.0);
    p.tensile = m.tensile;
    p.cohesion = m.cohesion;
    p.zeta = restitution_damping_ratio(m.restitution);
    p.zeta_t = restitution_damping_ratio(m.tangential_restitution);
    p.rolling = m.rolling_friction;
    return p;
  }

  /// Particle–block contact between a particle of material `particle` and a block of material
  /// `block`: the particle's moduli enter Eq. 27 (the spring spans the particle radius R; the
  /// block's own compliance is in its finite elements), the weaker strengths apply.
  static params particle_block(const contact_material& particle, const contact_material& block) {
    params p = weaker_pair(particle, "particle material", block, "block material");
    p.rolling = particle.rolling_friction;
    return p;
  }

  /// Particle–particle contact between materials `a` and `b`: the two halves in series
  /// (series_modulus), the weaker strengths.
  static params particle_particle(const contact_material& a, const contact_material& b) {
    params p = weaker_pair(a, "particle material", b, "particle material");
    p.young = series_modulus(a.young, b.young);
    p.shear = series_modulus(a.shear_modulus(), b.shear_modulus());
    p.rolling = 0.5 * (a.rolling_friction + b.rolling_friction);
    return p;
  }

  template <int D>
  static contact_stiffness stiffness(const params& p, const contact_kinematics<D>& k) {
    switch (k.kind) {
      case contact_kind::particle_block:
        return particle_block_stiffness<D>(p.young, p.shear, k.radius_2);
      case contact_kind::particle_particle:
        return particle_particle_stiffness<D>(p.young, p.shear, k.radius_1, k.radius_2, k.overlap);
      default:
        return block_block_stiffness(p.young, p.shear, k.area, k.spring_length);
    }
  }

  /// A bond with the initial strengths T0, C0 of `p` (Eqs. 19–21 act on it until it breaks).
  template <int D>
  static state<D> bonded_state(const params& p) {
    state<D> s;
    s.tensile = p.tensile;
    s.cohesion = p.cohesion;
    return s;
  }
  /// A bond with the given strengths (a replaced element's own, model_settings::bond_strength).
  template <int D>
  static state<D> bonded_state(const params&, double tensile, double cohesion) {
    state<D> s;
    s.tensile = tensile;
    s.cohesion = cohesion;
    return s;
  }

  /// Starts a contact with a given elastic normal force `fn` (positive in compression) and shear
  /// force `fs` on body 2: the forces a generated particle inherits from the element's stress
  /// (Eq. 30). Strengths already in `s` (a bond) are kept; Eqs. 19–21 act from the first step.
  template <int D>
  static void preload(state<D>& s, double fn, const vec<D>& fs) {
    s.fn = fn;
    s.fs = fs;
    s.started = true;
  }

  /// Whether contacts of `p` carry a rolling couple (the driver then fills
  /// contact_kinematics::rotation, which costs a block feature's rigid-rotation fit).
  static bool rolls(const params& p) { return p.rolling > 0.0; }

  /// The rolling radius R_r of a contact: R₁R₂/(R₁ + R₂) for a pair, R for a particle on a block
  /// (radius_1 = 0), 0 for block–block contacts.
  template <int D>
  static double rolling_radius(const contact_kinematics<D>& k) {
    if (k.radius_1 > 0.0 && k.radius_2 > 0.0)
      return k.radius_1 * k.radius_2 / (k.radius_1 + k.radius_2);
    return k.radius_2;
  }

  /// The state when the two bodies swap roles: the shear force on body 2 changes sign; the
  /// normal force and the bond strengths are symmetric (solve/spatial_sort.hpp).
  template <int D>
  static void mirror(state<D>& s) {
    s.fs = -s.fs;
  }

  /// True while the contact still has tensile strength or cohesion.
  template <int D>
  static bool intact(const state<D>& s) {
    return s.tensile > 0.0 || s.cohesion > 0.0;
  }

  template <int D>
  static contact_force<D> force(const params& p, state<D>& s, const contact_kinematics<D>& k) {
    const contact_stiffness kk = stiffness<D>(p, k);
    const vec<D>& n = k.normal;
    const double area = equivalent_area<D>(k);
    const double du_n = k.du.dot(n);
    const bool first = !s.started;
    if (first) {
      s.started = true;
      s.fn = intact(s) ? 0.0 : kk.normal * std::max(k.overlap, 0.0);
      s.fs.setZero();
    } else {
      // 1. rotate the old shear force into the new contact plane, keeping its magnitude
      const double old = s.fs.norm();
      vec<D> fs = s.fs - s.fs.dot(n) * n;
      const double projected = fs.norm();
      if (projected > 0.0) fs *= old / projected;
      // 2.–3. Eqs. 15–17
      const vec<D> du_t = k.du - du_n * n;
      s.fn -= kk.normal * du_n;
      s.fs = fs - kk.tangential * du_t;
    }
    const double cohesion_now = s.cohesion;
    // 4. Eq. 19: tensile cutoff (for T = 0 it keeps the normal force compressive)
    if (-s.fn >= s.tensile * area) {
      s.fn = -s.tensile * area;
      s.tensile = 0.0;
      s.cohesion = 0.0;
    }
    // 5. Eqs. 20–21: shear limit
    const double tau_max = s.fn * p.tan_phi + cohesion_now * area;
    const double fs_mag = s.fs.norm();
    const bool slides = fs_mag >= tau_max;
    if (slides) {
      if (tau_max > 0.0 && fs_mag > 0.0) {
        s.fs *= tau_max / fs_mag;
      } else {
        s.fs.setZero();
      }
      s.tensile = 0.0;
      s.cohesion = 0.0;
    }
    // The contact's own dashpot (ζ on this K_n and m*) and a damping policy's. The sum is only
    // formed for ζ > 0, so a lossless contact computes exactly what it did without restitution.
    const double cn =
        p.zeta > 0.0 ? k.normal_dashpot + lagged_dashpot(p.zeta, kk.normal, k.reduced_mass, k.dt)
                     : k.normal_dashpot;
    double dashpot = 0.0;
    if (cn > 0.0 && k.dt > 0.0) {
      const double vn = du_n / k.dt;
      // The first and last step of an impact take their share of the dashpot, with the credit
      // against damping an overlap twice (law/restitution.hpp). A bond holds across a gap and
      // is always damped in full.
      const double share = intact(s) ? 1.0 : impact_dashpot_share(k.overlap, vn, k.dt, s.credit);
      dashpot = -cn * vn * share;
    }
    contact_force<D> out;
    out.normal = s.fn + dashpot;
    out.force = out.normal * n + s.fs;
    out.stiffness = kk;
    // The tangential dashpot of a stuck contact, the total capped at the Eq. 20 limit.
    if (p.zeta_t > 0.0 && !slides && k.dt > 0.0) {
      const double ct = lagged_dashpot(p.zeta_t, kk.tangential, k.reduced_mass, k.dt);
      const vec<D> vt = (k.du - du_n * n) / k.dt;
      vec<D> ft = s.fs - ct * vt;
      const double ft_mag = ft.norm();
      if (ft_mag > tau_max) ft *= std::max(tau_max, 0.0) / ft_mag;
      out.force = out.normal * n + ft;
    }
    if (p.rolling > 0.0 && k.kind != contact_kind::block_block &&
        k.kind != contact_kind::block_edge)
      out.torque = rolling_couple<D>(p, s, k, kk.tangential, first);
    return out;
  }

 private:
  /// What particle–block and particle–particle contacts share: both materials checked, the
  /// parameters of `a`, with the smaller friction angle and strengths of the two and the damping
  /// ratios of the pair's restitution (pair_restitution).
  static params weaker_pair(const contact_material& a, const char* a_role,
                            const contact_material& b, const char* b_role) {
    a.validate(a_role);
    b.validate(b_role);
    params p = from(a);
    p.tan_phi = std::tan(std::min(a.friction_deg, b.friction_deg) * std::numbers::pi / 180.0);
    p.tensile = std::min(a.tensile, b.tensile);
    p.cohesion = std::min(a.cohesion, b.cohesion);
    p.zeta = restitution_damping_ratio(pair_restitution(a.restitution, b.restitution));
    p.zeta_t = restitution_damping_ratio(
        pair_restitution(a.tangential_restitution, b.tangential_restitution));
    return p;
  }

  /// Advances the rolling couple M_r of s over the step (see the file comment) and returns it.
  template <int D>
  static angular<D> rolling_couple(const params& p, state<D>& s, const contact_kinematics<D>& k,
                                   double kt, bool first) {
    const double rr = rolling_radius<D>(k);
    const double limit = p.rolling * rr * std::max(s.fn, 0.0);
    angular<D> m = s.rolling;
    if (!first) {
      angular<D> turn = k.rotation;
      if constexpr (D == 3) {
        const vec<D>& n = k.normal;
        turn -= turn.dot(n) * n;  // twisting about n is not rolling
        const double old = m.norm();
        m -= m.dot(n) * n;
        const double projected = m.norm();
        if (projected > 0.0) m *= old / projected;
      }
      m -= kt * rr * rr * turn;
    }
    if constexpr (D == 2) {
      m = std::clamp(m, -limit, limit);
    } else {
      const double mag = m.norm();
      if (mag > limit) m *= mag > 0.0 ? limit / mag : 0.0;
    }
    s.rolling = m;
    return m;
  }
};

}  // namespace bpcm
