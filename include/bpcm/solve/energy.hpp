#pragma once
/// \file
/// Energy budget observer for model::run_until. After every step it measures
///
///   kinetic      ½ m v² (translation, nodes and particles) and ½ I ω² (particle rotation),
///                with the leap-frog half-step velocities the model stores;
///   strain       Σ_e V_e ½ σ : C⁻¹ : σ over live elements: the elastic (complementary) energy
///                of the block stresses, from the law's elastic moduli K and G, at x^{n+½};
///   potential    −Σ m g · x^{n+½}, at the midpoint x^{n+1} − ½Δt v^{n+½} of the last step, the
///                position that goes with half-step velocities (with x^{n+1} a body in free
///                fall would gain ½ m g² Δt per step and second of energy that it does not
///                have);
///
/// and accumulates the work of each kind of force over the step, with the force at t_n and the
/// mean velocity ½(v^{n−½} + v^{n+½}) (for which leap-frog conserves ½ m v² exactly):
///
///   internal     element forces −V σ ∇N, recomputed at x^n from the stored stresses;
///   contacts     everything else that acts on nodes and particles: the total force minus the
///                internal forces and gravity (particle–particle, particle–block and block–block
///                contacts, bonds, friction, dashpots), torques included;
///   damping      the force the damping policy removed, damp(F, v) − F;
///   supports     the work of the reactions that hold prescribed velocity components.
///
/// The balance residual is ΔK + ΔU + ΔP − W_contacts − W_damping − W_supports: zero for elastic
/// blocks (the strain energy is measured from the stresses, independently of the internal
/// work). −W_contacts is what the contacts took: spring energy stored at the moment plus what
/// friction, bond breaking and dashpots dissipated. `block_dissipation` = −W_internal − ΔU is
/// the plastic work of the blocks (zero for elastic blocks up to the incremental update's
/// error). Replacement of elements by particles releases strain energy that this budget does not
/// book: runs with replacement show it as a jump in the residual.

#include <array>
#include <cmath>
#include <concepts>
#include <ostream>
#include <vector>

#include "bpcm/block/element_kinematics.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/dimension.hpp"
#include "bpcm/law/elastic_moduli.hpp"

namespace bpcm {

namespace detail {
/// The elastic moduli of a block law's parameters (linear_elastic or mohr_coulomb_softening).
template <class P>
const elastic_moduli& elastic_moduli_of(const P& p) {
  if constexpr (requires { p.elastic; }) {
    return p.elastic;
  } else {
    static_assert(
        requires { p.input.elastic; }, "bpcm: energy_budget needs the block law's elastic moduli");
    return p.input.elastic;
  }
}

/// ½ σ : C⁻¹ : σ = ½ (p²/K + s:s / 2G), s the deviator (Voigt shear slots counted twice).
inline double complementary_energy_density(const voigt& s, const elastic_moduli& e) {
  const double p = (s[0] + s[1] + s[2]) / 3.0;
  const double d0 = s[0] - p, d1 = s[1] - p, d2 = s[2] - p;
  const double ss = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
  return 0.5 * (p * p / e.bulk + ss / (2.0 * e.shear));
}

template <int D>
double dot_angular(const angular<D>& a, const angular<D>& b) {
  if constexpr (D == 2) {
    return a * b;
  } else {
    return a.dot(b);
  }
}
}  // namespace detail

/// One row of the budget (J, per metre of thickness in 2D).
struct energy_row {
  double time = 0.0;
  long long step = 0;
  double kinetic_translation = 0.0, kinetic_rotation = 0.0, strain = 0.0, potential = 0.0;
  double work_internal = 0.0, work_contacts = 0.0, work_damping = 0.0, work_supports = 0.0;
  double block_dissipation = 0.0;  ///< −W_internal − ΔU
  double residual = 0.0;           ///< ΔK + ΔU + ΔP − W_contacts − W_damping − W_supports

  double mechanical() const { return kinetic_translation + kinetic_rotation + strain + potential; }
  static void header(std::ostream& out) {
    out << "time,step,kinetic_translation,kinetic_rotation,strain,potential,work_internal,"
           "work_contacts,work_damping,work_supports,block_dissipation,residual\n";
  }
  void write(std::ostream& out) const {
    out << time << ',' << step << ',' << kinetic_translation << ',' << kinetic_rotation << ','
        << strain << ',' << potential << ',' << work_internal << ',' << work_contacts << ','
        << work_damping << ',' << work_supports << ',' << block_dissipation << ',' << residual
        << '\n';
  }
};

/// The observer for a model of dimension D; `rows` holds every `every`-th observed step.
template <int D>
class energy_budget {
 public:
  explicit energy_budget(int every = 1) : every_(every) {}

  const energy_row& current() const { return row_; }
  const energy_row& initial() const { return first_; }
  std::vector<energy_row> rows;

  /// The largest magnitude of any term so far: the scale the residual is judged against.
  double scale() const { return scale_; }

  template <class M>
  void operator()(const M& m) {
    static_assert(M::D == D, "bpcm: energy_budget<D> observes a model of another dimension");
    using E = typename M::element_type;
    const auto& n = m.blocks.nodes;
    const auto& p = m.particles;
    const auto& el = m.blocks.elements;
    const vec<D> g = m.gravity();
    const double dt = m.time_step();
    energy_row r = row_;
    r.time = m.time;
    r.step = m.step_count;
    // Particles generated since the last call start with their own velocity as the previous.
    for (index i = static_cast<index>(pv_.size()); started_ && i < p.size(); ++i) {
      pv_.push_back(p.v[i]);
      pw_.push_back(p.w[i]);
    }
    if (started_) {
      // Work over the step just taken, with F^n and ½(v^{n−½} + v^{n+½}).
      std::vector<vec<D>> internal(static_cast<std::size_t>(n.size()), vec<D>::Zero());
      for (index e = 0; e < el.size(); ++e) {
        if (!el.alive[e]) continue;
        typename E::coordinates x;
        for (int k = 0; k < E::nodes; ++k) x[k] = x_[el.nodes[e][k]];
        const auto f =
            internal_forces<E>(E::shape_gradients(x), E::signed_measure(x), el.stress[e]);
        for (int k = 0; k < E::nodes; ++k) internal[el.nodes[e][k]] += f.col(k);
      }
      for (index i = 0; i < n.size(); ++i) {
        const vec<D> vm = 0.5 * (v_[i] + n.v[i]) * dt;
        const vec<D> fg = n.m[i] * g;
        const vec<D> fc = n.f[i] - internal[i] - fg;
        for (int k = 0; k < D; ++k) {
          r.work_internal += internal[i][k] * vm[k];
          r.work_contacts += fc[k] * vm[k];
          if (n.is_fixed(i, k)) {
            r.work_supports -= n.f[i][k] * vm[k];
          } else if (n.m[i] > 0.0) {
            r.work_damping += (m.blocks.damping.damp(n.f[i][k], v_[i][k]) - n.f[i][k]) * vm[k];
          }
        }
      }
      for (index i = 0; i < p.size(); ++i) {
        const vec<D> vm = 0.5 * (pv_[i] + p.v[i]) * dt;
        const angular<D> wm = 0.5 * (pw_[i] + p.w[i]) * dt;
        const vec<D> fc = p.fixed[i] ? p.f[i] : (p.f[i] - p.m[i] * g).eval();
        r.work_contacts += fc.dot(vm) + detail::dot_angular<D>(p.torque[i], wm);
        if (p.fixed[i]) {
          r.work_supports -= p.f[i].dot(vm) + detail::dot_angular<D>(p.torque[i], wm);
        } else {
          for (int k = 0; k < D; ++k)
            r.work_damping += (m.blocks.damping.damp(p.f[i][k], pv_[i][k]) - p.f[i][k]) * vm[k];
          if constexpr (D == 2) {
            r.work_damping += (m.blocks.damping.damp(p.torque[i], pw_[i]) - p.torque[i]) * wm;
          } else {
            for (int k = 0; k < 3; ++k)
              r.work_damping +=
                  (m.blocks.damping.damp(p.torque[i][k], pw_[i][k]) - p.torque[i][k]) * wm[k];
          }
        }
      }
    }
    // State terms at the end of the step.
    r.kinetic_translation = r.kinetic_rotation = r.strain = r.potential = 0.0;
    for (index i = 0; i < n.size(); ++i) {
      r.kinetic_translation += 0.5 * n.m[i] * n.v[i].squaredNorm();
      r.potential -= n.m[i] * g.dot(n.x[i] - 0.5 * dt * n.v[i]);
    }
    for (index i = 0; i < p.size(); ++i) {
      r.kinetic_translation += 0.5 * p.m[i] * p.v[i].squaredNorm();
      r.kinetic_rotation += 0.5 * p.inertia[i] * detail::dot_angular<D>(p.w[i], p.w[i]);
      if (!p.fixed[i]) r.potential -= p.m[i] * g.dot(p.x[i] - 0.5 * dt * p.v[i]);
    }
    for (index e = 0; e < el.size(); ++e) {
      if (!el.alive[e]) continue;
      // The stored stress belongs to x^{n+1}'s predecessor x^n (it was updated with v^{n−½});
      // half the elastic increment of the next step, from v^{n+½}, brings it to x^{n+½}, where
      // the kinetic and potential terms are taken.
      const auto& mod = detail::elastic_moduli_of(m.blocks.material_of(e).law);
      const typename E::coordinates x = m.blocks.coordinates(e);
      std::array<vec<D>, E::nodes> v;
      for (int k = 0; k < E::nodes; ++k) v[k] = n.v[el.nodes[e][k]];
      const mat<D> l = velocity_gradient<E>(E::shape_gradients(x), v);
      const voigt mid = el.stress[e] + 0.5 * mod.stress_increment(strain_increment<D>(l, dt));
      r.strain += E::signed_measure(x) * detail::complementary_energy_density(mid, mod);
    }
    if (!started_) {
      first_ = r;
      started_ = true;
    }
    const double d_k = r.kinetic_translation + r.kinetic_rotation - first_.kinetic_translation -
                       first_.kinetic_rotation;
    const double d_u = r.strain - first_.strain;
    const double d_p = r.potential - first_.potential;
    r.block_dissipation = -r.work_internal - d_u;
    r.residual = d_k + d_u + d_p - r.work_contacts - r.work_damping - r.work_supports;
    for (double t :
         {r.kinetic_translation + r.kinetic_rotation, r.strain, std::abs(d_p),
          std::abs(r.work_contacts), std::abs(r.work_damping), std::abs(r.work_supports)})
      scale_ = std::max(scale_, t);
    row_ = r;
    if (every_ > 0 && (calls_++ % every_) == 0) rows.push_back(r);
    x_ = n.x;
    v_ = n.v;
    pv_ = p.v;
    pw_ = p.w;
  }

 private:
  int every_;
  long long calls_ = 0;
  bool started_ = false;
  double scale_ = 0.0;
  energy_row row_{}, first_{};
  std::vector<vec<D>> x_, v_, pv_;  // node positions and velocities, particle velocities
  std::vector<angular<D>> pw_;      // of the previous call
};

}  // namespace bpcm
