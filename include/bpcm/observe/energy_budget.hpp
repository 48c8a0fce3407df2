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
///   viscous      the element viscosity's nodal forces (block/element_damping.hpp), with v^{n−½};
///   supports     the work of the reactions that hold prescribed velocity components.
///
/// Replacement (paper §3.3) changes the measured terms without any force doing work: the
/// element's strain energy V ½ σ:C⁻¹:σ leaves the blocks (`replaced_strain`), its mass leaves
/// its nodes with their kinetic and potential energy and reappears in the particles with the
/// Eq. 29 velocities at the particles' centres (`replacement_kinetic`, `replacement_potential`:
/// nonzero where the generation policy does not keep the element's kinetic energy or mass
/// centre; `replacement_lumping` is the part of the kinetic change that the lumped nodal masses
/// carried beyond the element's true mass distribution, model::replacement_record::
/// kinetic_lumping). The budget measures the state terms of the step
/// twice, as they were before the step's replacements (the nodal masses, live elements and
/// particles of the previous call) and after, and books the difference as `replacement` (the
/// change of K + U + P by replacement, negative when energy is released). The work of a step
/// with replacements is taken with the forces that acted in it: the replaced elements' internal
/// forces, the nodal masses and supports before the replacement, the old particles only. The
/// Eq. 30 preload of the new particles' first contacts stores spring energy F²/2k without work
/// (model::replacement_record::preload_energy): `preload` sums it; the contacts give it back as
/// work later.
///
/// The work of a step is taken over its kick interval ½(Δt_old + Δt), as the variable-step
/// leap-frog kicks (solve/model.hpp). The midpoint potential pairs exactly with the gravity work
/// only at a constant step; the difference when Δt changes, −¼ Σ m g·(v^{n+½} − v^{n−½})
/// (Δt − Δt_old), is booked as `step_change` (replacement re-estimates the stable step, which
/// small particles can cut by a factor 7).
///
/// The balance residual is ΔK + ΔU + ΔP − W_contacts − W_damping − W_supports − replacement −
/// step_change: zero for elastic blocks (the strain energy is measured from the stresses,
/// independently of the internal work). −W_contacts + preload is what the contacts took: spring
/// energy stored at the moment plus what friction, bond breaking and dashpots dissipated.
/// `block_dissipation` = −W_internal − (ΔU + replaced_strain) is the plastic work of the blocks
/// (zero for elastic blocks up to the incremental update's error); with plastic blocks the residual
/// is −block_dissipation, as the internal work is not measured independently of ΔU, so the closure
/// to judge is residual + block_dissipation, and the energy accounted for, K + U + P − W_contacts +
/// preload − W_damping + block_dissipation (`accounted()`), must not exceed the initial K + U + P
/// plus the supports' work: replacement releases energy, it does not make it.

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <ostream>
#include <vector>

#include "bpcm/block/element_kinematics.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/dimension.hpp"
#include "bpcm/law/elastic_moduli.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

namespace detail {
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
  /// Work of the element viscosity (block/element_damping.hpp), ≤ 0: what it dissipated.
  double work_viscous = 0.0;
  double block_dissipation = 0.0;  ///< −W_internal − (ΔU + replaced_strain)
  /// ΔK + ΔU + ΔP − W_contacts − W_damping − W_viscous − W_supports − replacement − step_change
  double residual = 0.0;
  double replaced_strain = 0.0;        ///< strain energy of the replaced elements when replaced
  double replacement = 0.0;            ///< change of K + U + P by replacements
  double replacement_kinetic = 0.0;    ///< the part of `replacement` that is K
  double replacement_potential = 0.0;  ///< the part of `replacement` that is P
  /// The part of `replacement_kinetic` that is mass lumping, Σ (K_c − K_l) ≤ 0 over the replaced
  /// elements: their lumped nodal masses carried more kinetic energy of rotation and deformation
  /// than their true mass distribution has (couple/replacement.hpp).
  double replacement_lumping = 0.0;
  double preload = 0.0;      ///< spring energy the Eq. 30 preload put into contacts
  double step_change = 0.0;  ///< shift of the midpoint potential at changes of Δt

  double mechanical() const { return kinetic_translation + kinetic_rotation + strain + potential; }
  /// K + U + P plus what contacts, damping and block plasticity took (supports' work aside).
  double accounted() const {
    return mechanical() - work_contacts + preload - work_damping - work_viscous +
           block_dissipation - step_change;
  }
  static void header(std::ostream& out) {
    out << "time,step,kinetic_translation,kinetic_rotation,strain,potential,work_internal,"
           "work_contacts,work_damping,work_supports,block_dissipation,residual,"
           "replaced_strain,replacement,replacement_kinetic,replacement_potential,"
           "preload,step_change,work_viscous,replacement_lumping\n";
  }
  void write(std::ostream& out) const {
    out << time << ',' << step << ',' << kinetic_translation << ',' << kinetic_rotation << ','
        << strain << ',' << potential << ',' << work_internal << ',' << work_contacts << ','
        << work_damping << ',' << work_supports << ',' << block_dissipation << ',' << residual
        << ',' << replaced_strain << ',' << replacement << ',' << replacement_kinetic << ','
        << replacement_potential << ',' << preload << ',' << step_change << ',' << work_viscous
        << ',' << replacement_lumping << '\n';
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
    // The step just taken: a replacement at its end may have re-estimated the model's step.
    const double dt = started_ ? m.time - row_.time : m.time_step();
    energy_row r = row_;
    r.time = m.time;
    r.step = m.step_count;
    double preload_total = 0.0;
    for (const auto& rec : m.replacements) preload_total += rec.preload_energy;
    // The block nodes' part of a multi-rate step was booked at its substeps (node_substep); their
    // last substep is the step of their half-step velocities.
    const bool substepped = node_calls_ > 0;
    if (!substepped && m.last_step_substeps() > 1 && started_)
      fail("energy_budget: the last step took ", m.last_step_substeps(),
           " block-node substeps that the budget did not see; pass it to model::run_until or "
           "model::step_with so that it is called at each substep");
    const double node_dt =
        substepped || (!started_ && m.last_step_substeps() > 1) ? m.node_step() : dt;
    // The nodal velocities v^{n+½} of the step. A node that the step's replacements left without
    // a live element was clamped afterwards (mass and velocity zero): its velocity in the step is
    // (x^{n+1} − x^n)/Δt.
    end_v_ = n.v;
    if (started_)
      for (index i = 0; i < n.size(); ++i)
        if (n.fixed[i] != fixed_[i]) end_v_[i] = (n.x[i] - x_[i]) / node_dt;
    if (started_) {
      // Work over the step just taken, with F^n, ½(v^{n−½} + v^{n+½}) and the kick interval
      // ½(Δt_old + Δt) of the variable-step leap-frog (for which ΔK = F·v̄ of the interval
      // exactly), and with the elements, nodal masses, supports and particles that took part in
      // it (before its replacements).
      const double kick = 0.5 * (dt_ + dt);
      if (!substepped) add_node_work(m, r, dt_, dt, end_v_);
      for (index i = 0; i < static_cast<index>(pv_.size()); ++i) {
        const vec<D> vm = 0.5 * (pv_[i] + p.v[i]) * kick;
        const angular<D> wm = 0.5 * (pw_[i] + p.w[i]) * kick;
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
      // The midpoint potential, −m g·x^{n+½} with x^{n+½} = x^n + ½Δt v^{n+½}, pairs with the
      // gravity work m g·½(v^{n−½} + v^{n+½}) ½(Δt_old + Δt) only at a constant step: when Δt
      // changes (after a replacement, at the periodic re-estimate) the two differ by
      // −¼ Σ m g·(v^{n+½} − v^{n−½}) (Δt − Δt_old), energy that no force delivered.
      if (dt != dt_) {
        double gv = 0.0;
        if (!substepped)
          for (index i = 0; i < n.size(); ++i) gv += mass_[i] * g.dot(end_v_[i] - v_[i]);
        for (index i = 0; i < static_cast<index>(pv_.size()); ++i)
          if (!p.fixed[i]) gv += p.m[i] * g.dot(p.v[i] - pv_[i]);
        r.step_change -= 0.25 * gv * (dt - dt_);
      }
    } else {
      preload0_ = preload_total;
    }
    // State terms at the end of the step, after its replacements.
    const terms now = state_terms<E>(m, n.m, n.v, el.alive, p.size(), dt, node_dt);
    if (started_ && static_cast<index>(m.replacements.size()) > replacements_) {
      // The same terms as they were before the replacements of this step.
      const terms before =
          state_terms<E>(m, mass_, end_v_, alive_, static_cast<index>(pv_.size()), dt, node_dt);
      r.replaced_strain += before.strain - now.strain;
      r.replacement += now.total() - before.total();
      r.replacement_kinetic += now.kinetic_translation + now.kinetic_rotation -
                               before.kinetic_translation - before.kinetic_rotation;
      r.replacement_potential += now.potential - before.potential;
      for (std::size_t k = static_cast<std::size_t>(replacements_); k < m.replacements.size(); ++k)
        r.replacement_lumping += m.replacements[k].kinetic_lumping;
    }
    r.kinetic_translation = now.kinetic_translation;
    r.kinetic_rotation = now.kinetic_rotation;
    r.strain = now.strain;
    r.potential = now.potential;
    r.preload = preload_total - preload0_;
    if (!started_) {
      first_ = r;
      started_ = true;
    }
    const double d_k = r.kinetic_translation + r.kinetic_rotation - first_.kinetic_translation -
                       first_.kinetic_rotation;
    const double d_u = r.strain - first_.strain;
    const double d_p = r.potential - first_.potential;
    r.block_dissipation = -r.work_internal - d_u - r.replaced_strain;
    r.residual = d_k + d_u + d_p - r.work_contacts - r.work_damping - r.work_viscous -
                 r.work_supports - r.replacement - r.step_change;
    for (double t : {r.kinetic_translation + r.kinetic_rotation, r.strain, std::abs(d_p),
                     std::abs(r.work_contacts), std::abs(r.work_damping), std::abs(r.work_viscous),
                     std::abs(r.work_supports), std::abs(r.replacement), r.preload})
      scale_ = std::max(scale_, t);
    row_ = r;
    if (every_ > 0 && (calls_++ % every_) == 0) rows.push_back(r);
    x_ = n.x;
    v_ = n.v;
    mass_ = n.m;
    fixed_ = n.fixed;
    alive_ = el.alive;
    pv_ = p.v;
    pw_ = p.w;
    replacements_ = static_cast<index>(m.replacements.size());
    dt_ = dt;
    node_dt_ = node_dt;
    node_calls_ = 0;
  }

  /// The block nodes' work over one substep h of a multi-rate step (model::step_with calls it
  /// after each), booked as operator() books a single-rate step: with F at the substep's start,
  /// ½(v^{k−½} + v^{k+½}) and the kick interval ½(h_old + h).
  template <class M>
  void node_substep(const M& m) {
    if (!started_) return;
    const auto& n = m.blocks.nodes;
    const double h = m.node_step();
    add_node_work(m, row_, node_dt_, h, n.v);
    if (h != node_dt_) {
      // The nodes' share of the midpoint potential's shift at a change of step (operator()).
      const vec<D> g = m.gravity();
      double gv = 0.0;
      for (index i = 0; i < n.size(); ++i) gv += mass_[i] * g.dot(n.v[i] - v_[i]);
      row_.step_change -= 0.25 * gv * (h - node_dt_);
    }
    x_ = n.x;
    v_ = n.v;
    node_dt_ = h;
    ++node_calls_;
  }

 private:
  /// The work of the block nodes' forces over one step of theirs (Δt_old → Δt), from the
  /// positions, velocities and masses of the previous call to the velocities `end_v`.
  template <class M>
  void add_node_work(const M& m, energy_row& r, double dt_old, double dt,
                     const std::vector<vec<D>>& end_v) const {
    using E = typename M::element_type;
    const auto& n = m.blocks.nodes;
    const auto& el = m.blocks.elements;
    const vec<D> g = m.gravity();
    const double kick = 0.5 * (dt_old + dt);
    // Scratch kept between calls: at n substeps a step calls this n times.
    std::vector<vec<D>>& internal = internal_scratch_;
    std::vector<vec<D>>& viscous = viscous_scratch_;
    internal.assign(static_cast<std::size_t>(n.size()), vec<D>::Zero());
    viscous.assign(static_cast<std::size_t>(n.size()), vec<D>::Zero());
    for (index e = 0; e < el.size(); ++e) {
      if (!alive_[e]) continue;
      typename E::coordinates x;
      std::array<vec<D>, E::nodes> v;
      for (int k = 0; k < E::nodes; ++k) {
        x[k] = x_[el.nodes[e][k]];
        v[k] = v_[el.nodes[e][k]];
      }
      const auto grad = E::shape_gradients(x);
      const double volume = E::signed_measure(x);
      const auto f = internal_forces<E>(grad, volume, el.stress[e]);
      for (int k = 0; k < E::nodes; ++k) internal[el.nodes[e][k]] += f.col(k);
      // The element viscosity acted with v^{n−½}, as in the step.
      const voigt sv = m.blocks.viscous_stress_of(e, x, v, dt_old);
      if (sv.isZero(0.0)) continue;
      const auto fv = internal_forces<E>(grad, volume, sv);
      for (int k = 0; k < E::nodes; ++k) viscous[el.nodes[e][k]] += fv.col(k);
    }
    for (index i = 0; i < n.size(); ++i) {
      const vec<D> vm = 0.5 * (v_[i] + end_v[i]) * kick;
      const vec<D> fg = mass_[i] * g;
      const vec<D> fc = n.f[i] - internal[i] - viscous[i] - fg;
      for (int k = 0; k < D; ++k) {
        r.work_internal += internal[i][k] * vm[k];
        r.work_viscous += viscous[i][k] * vm[k];
        r.work_contacts += fc[k] * vm[k];
        if (fixed_[i] & (1u << k)) {
          r.work_supports -= n.f[i][k] * vm[k];
        } else if (mass_[i] > 0.0) {
          r.work_damping += (m.blocks.damping.damp(n.f[i][k], v_[i][k]) - n.f[i][k]) * vm[k];
        }
      }
    }
  }

  struct terms {
    double kinetic_translation = 0.0, kinetic_rotation = 0.0, strain = 0.0, potential = 0.0;
    double total() const { return kinetic_translation + kinetic_rotation + strain + potential; }
  };

  /// K, U and P with the given nodal masses and velocities, live elements and the first
  /// `particle_count` particles (the model's now, or the state before the step's replacements).
  template <class E, class M, class Alive>
  static terms state_terms(const M& m, const std::vector<double>& mass,
                           const std::vector<vec<D>>& velocity, const Alive& alive,
                           index particle_count, double dt, double node_dt) {
    const auto& n = m.blocks.nodes;
    const auto& p = m.particles;
    const auto& el = m.blocks.elements;
    const vec<D> g = m.gravity();
    terms s;
    for (index i = 0; i < n.size(); ++i) {
      s.kinetic_translation += 0.5 * mass[i] * velocity[i].squaredNorm();
      s.potential -= mass[i] * g.dot(n.x[i] - 0.5 * node_dt * velocity[i]);
    }
    for (index i = 0; i < particle_count; ++i) {
      s.kinetic_translation += 0.5 * p.m[i] * p.v[i].squaredNorm();
      s.kinetic_rotation += 0.5 * p.inertia[i] * detail::dot_angular<D>(p.w[i], p.w[i]);
      if (!p.fixed[i]) s.potential -= p.m[i] * g.dot(p.x[i] - 0.5 * dt * p.v[i]);
    }
    for (index e = 0; e < el.size(); ++e) {
      if (!alive[e]) continue;
      // At x^{n+½} (block/element_kinematics.hpp); a replaced element keeps its last stress.
      const typename E::coordinates x = m.blocks.coordinates(e);
      std::array<vec<D>, E::nodes> v;
      for (int k = 0; k < E::nodes; ++k) v[k] = velocity[el.nodes[e][k]];
      s.strain += midstep_strain_energy<E>(
          x, v, el.stress[e],
          elastic_moduli_of<typename M::block_law_type>(m.blocks.material_of(e).law), node_dt);
    }
    return s;
  }

  int every_;
  long long calls_ = 0;
  bool started_ = false;
  double scale_ = 0.0, preload0_ = 0.0, dt_ = 0.0;
  double node_dt_ = 0.0;  // the block nodes' last step (Δt at one rate)
  mutable std::vector<vec<D>> internal_scratch_, viscous_scratch_;  // add_node_work's
  int node_calls_ = 0;  // node_substep calls since the last operator()
  energy_row row_{}, first_{};
  // Of the previous call: node positions, velocities, masses and support masks, live elements,
  // particle velocities (their count is the particles that existed), replacement records.
  std::vector<vec<D>> x_, v_, pv_, end_v_;
  std::vector<double> mass_;
  std::vector<std::uint8_t> fixed_;
  std::vector<std::uint8_t> alive_;
  std::vector<angular<D>> pw_;
  index replacements_ = 0;
};

}  // namespace bpcm
