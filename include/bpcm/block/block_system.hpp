#pragma once
/// \file
/// The block half of the model: nodes, elements and bodies, with one explicit step composed of
/// the pieces of this folder (docs/theory.md §1.7, §2.2):
///   1. per element: shape gradients at x^n, velocity gradient of v^{n−1/2} on the midpoint
///      configuration x^{n−1/2} (midstep_velocity_gradient), Jaumann rotation of the old stress,
///      strain increment, block-law update, internal nodal forces (with the element viscosity of
///      block/element_damping.hpp where the material has one);
///   2. per node: gather of the element forces (fixed order, so results do not depend on the
///      thread count), gravity;
///   3. leap-frog update with the damping policy and the prescribed velocities.
/// A later model adds contact forces between steps 2 and 3, which is why the steps are public.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "bpcm/block/body.hpp"
#include "bpcm/block/element_damping.hpp"
#include "bpcm/block/element_kinematics.hpp"
#include "bpcm/block/element_stable_step.hpp"
#include "bpcm/block/element_store.hpp"
#include "bpcm/block/node_integrator.hpp"
#include "bpcm/block/node_store.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/core/step_limit.hpp"
#include "bpcm/law/damping.hpp"

namespace bpcm {

template <element E, block_law L, damping_policy Damping = no_damping>
class block_system {
 public:
  static constexpr int dim = E::dim;
  static constexpr int D = E::dim;
  using element_type = E;
  using law_type = L;

  node_store<D> nodes;
  element_store<E, L> elements;
  std::vector<block_body<L>> bodies;
  vec<D> gravity = vec<D>::Zero();
  Damping damping{};

  block_system() = default;
  explicit block_system(Damping d) : damping(d) {}

  /// Adds a mesh as a new body of the given material and returns the body index. Elements must
  /// be correctly oriented (counter-clockwise / positive volume) and not degenerate.
  index add_body(const simplex_mesh<D>& mesh, const block_material<L>& material) {
    const index b = static_cast<index>(bodies.size());
    validate(material, b);
    require(!mesh.cells.empty(), "body ", b, ": the mesh has no cells");
    // Degeneracy is judged against the size of the mesh, so units do not matter.
    aabb<D> box;
    for (const auto& p : mesh.nodes) box.expand(p);
    const double extent = (box.hi - box.lo).maxCoeff();
    const double tiny = 1e-12 * std::pow(extent, D);
    const index n0 = nodes.size(), node_count = static_cast<index>(mesh.nodes.size());
    for (index c = 0; c < static_cast<index>(mesh.cells.size()); ++c) {
      typename E::coordinates x;
      for (int k = 0; k < E::nodes; ++k) {
        const index id = mesh.cells[c][k];
        require(id >= 0 && id < node_count, "body ", b, ": ", E::name, " element ", c,
                " refers to node ", id, " but the mesh has ", node_count, " nodes");
        x[k] = mesh.nodes[id];
      }
      const double v = E::signed_measure(x);
      require(v > 0.0 || std::abs(v) <= tiny, "body ", b, ": ", E::name, " element ", c,
              " is inverted (signed ", measure_name(), " ", v, ")");
      require(std::abs(v) > tiny, "body ", b, ": ", E::name, " element ", c,
              " is degenerate (signed ", measure_name(), " ", v, ")");
    }
    block_body<L> body{material, n0, node_count, elements.size(),
                       static_cast<index>(mesh.cells.size())};
    for (const auto& p : mesh.nodes) nodes.add(p);
    const typename L::state fresh = L::initial_state(material.law);
    for (const auto& cell : mesh.cells) {
      typename element_store<E, L>::connectivity conn;
      typename E::coordinates x;
      for (int k = 0; k < E::nodes; ++k) {
        conn[k] = n0 + cell[k];
        x[k] = mesh.nodes[cell[k]];
      }
      const double v = E::signed_measure(x);
      elements.add(conn, b, v, fresh);
      for (index id : conn) nodes.m[id] += lumped_node_mass<E>(material.density, v);
    }
    bodies.push_back(body);
    build_incidence();
    return b;
  }

  /// After the stores were read back whole (a checkpoint, io/checkpoint.hpp, which checks them
  /// against add_body first): rebuilds what the system derives from them, the node–element
  /// incidence.
  void restored() { build_incidence(); }

  const block_material<L>& material_of(index e) const { return bodies[elements.body[e]].material; }
  typename E::coordinates coordinates(index e) const {
    typename E::coordinates x;
    for (int k = 0; k < E::nodes; ++k) x[k] = nodes.x[elements.nodes[e][k]];
    return x;
  }
  double cohesion(index e) const { return L::cohesion(material_of(e).law, elements.state[e]); }
  double tensile_strength(index e) const {
    return L::tensile_strength(material_of(e).law, elements.state[e]);
  }

  /// The stable step, min over live elements of the one-element bound of
  /// block/element_stable_step.hpp (exact for regular simplices, below the limit of any other;
  /// docs/theory.md §2.3), with the element viscosity; without a safety factor: callers multiply
  /// by 0.5–0.8.
  double critical_time_step() const { return critical_element().critical; }

  /// critical_time_step() and the element (and its body) that sets it.
  step_limit critical_element() const {
    step_limit limit;
    for (index e = 0; e < elements.size(); ++e) {
      if (!elements.alive[e]) continue;
      const auto& mat = material_of(e);
      const shape_gradient_matrix<E> g = E::shape_gradients(coordinates(e));
      const double viscous = mat.damping_ratio > 0.0
                                 ? viscous_modulus(mat.damping_ratio, L::p_wave_modulus(mat.law),
                                                   mat.density, smallest_altitude<E>(g))
                                 : 0.0;
      const double dt =
          element_stable_step<E>(g, stiffest_modulus<D, L>(mat.law), mat.density, viscous);
      if (dt < limit.critical) limit = {dt, step_entity::element, e, elements.body[e]};
    }
    return limit;
  }

  void clear_forces() { nodes.clear_forces(); }

  /// Stress update over Δt from the current velocities and the internal forces of every live
  /// element, added to the nodal forces. Throws if an element has turned inside out.
  void add_internal_forces(double dt) {
    const index count = elements.size();
    element_forces_.resize(static_cast<std::size_t>(count));
    current_volume_.resize(static_cast<std::size_t>(count));
    BPCM_PARALLEL_FOR(count)
    for (index e = 0; e < count; ++e) element_step(e, dt);
    for (index e = 0; e < count; ++e)
      if (!(current_volume_[e] > 0.0))
        fail(E::name, " element ", e, " of body ", elements.body[e],
             " turned inside out during the step (signed ", measure_name(), " ", current_volume_[e],
             ")");
    // The element forces are one contiguous array of D-vectors, (element, local node) slot s at
    // s·D, so the gather reads them by offset instead of dividing each slot by the node count.
    static_assert(sizeof(nodal_forces<E>) == sizeof(double) * D * E::nodes);
    const double* forces = element_forces_.empty() ? nullptr : element_forces_.front().data();
    const index n = nodes.size();
    BPCM_PARALLEL_FOR(n)
    for (index i = 0; i < n; ++i) {
      vec<D> f = vec<D>::Zero();
      for (index k = incidence_offset_[i]; k < incidence_offset_[i + 1]; ++k)
        f += Eigen::Map<const vec<D>>(forces + incidence_[k] * D);
      nodes.f[i] += f;
    }
  }

  /// Body force m g on every node.
  void add_gravity() {
    if (gravity.isZero(0.0)) return;
    for (index i = 0; i < nodes.size(); ++i) nodes.f[i] += nodes.m[i] * gravity;
  }

  void integrate(double dt) {
    leapfrog_nodes(nodes, damping, dt);
    time += dt;
  }

  /// One complete block-only step.
  void step(double dt) {
    clear_forces();
    add_internal_forces(dt);
    add_gravity();
    integrate(dt);
  }

  double time = 0.0;

 private:
  static constexpr const char* measure_name() { return D == 2 ? "area" : "volume"; }

  /// Stage 1 of the step for one element (see the file comment). Flattened, so that the
  /// kinematics, the law and the force kernels are inlined and the stress stays in registers:
  /// called through them the element went through the stack at every stage, and the reloads of
  /// just-stored values cost more than the arithmetic.
  BPCM_FLATTEN void element_step(index e, double dt) {
    if (!elements.alive[e]) {
      element_forces_[e].setZero();
      current_volume_[e] = 1.0;
      return;
    }
    typename E::coordinates x;
    std::array<vec<D>, E::nodes> v;
    for (int k = 0; k < E::nodes; ++k) {
      x[k] = nodes.x[elements.nodes[e][k]];
      v[k] = nodes.v[elements.nodes[e][k]];
    }
    const double volume = E::signed_measure(x);
    current_volume_[e] = volume;
    if (!(volume > 0.0)) {  // reported after the loop: no throwing inside a parallel region
      element_forces_[e].setZero();
      return;
    }
    const shape_gradient_matrix<E> g = E::shape_gradients(x);
    const mat<D> l = midstep_velocity_gradient<E>(g, v, dt);
    // The stress is worked on in a local value, read from the store by the rotation and stored
    // once: a copy of the stored vector followed by reads of its components straddled the
    // copy's two stores, which the processor cannot forward (a stall per element).
    // The old stress turned half-way, to the midpoint configuration where the strain increment
    // belongs, updated there, and turned the rest of the way (docs/theory.md §1.7): adding the
    // midpoint increment to the stress turned all the way put it ½WΔt off its axes, a first-order
    // error that pumped energy into a spinning stressed block (2D, 60 rad/s: +2.3 % in 1 s).
    voigt stress = jaumann_half_rotated<D>(elements.stress[e], l, dt);
    const voigt de = strain_increment<D>(l, dt);
    const block_material<L>& mat = material_of(e);
    L::update(mat.law, elements.state[e], stress, de);
    stress = jaumann_half_rotated<D>(stress, l, dt);
    elements.stress[e] = stress;
    if (mat.damping_ratio > 0.0 && dt > 0.0) {
      const double bm = viscous_modulus(mat.damping_ratio, L::p_wave_modulus(mat.law), mat.density,
                                        smallest_altitude<E>(g));
      element_forces_[e] =
          internal_forces<E>(g, volume, (stress + viscous_stress(de, bm, dt)).eval());
    } else {
      element_forces_[e] = internal_forces<E>(g, volume, stress);
    }
  }

 public:
  /// The viscous stress of element e (block/element_damping.hpp) at positions x^n and velocities
  /// v^{n−½} of its nodes in a step dt, as the step computes it; zero without damping. The energy
  /// monitor books its work with the element's.
  voigt viscous_stress_of(index e, const typename E::coordinates& x,
                          const std::array<vec<D>, E::nodes>& v, double dt) const {
    const block_material<L>& mat = material_of(e);
    if (!(mat.damping_ratio > 0.0)) return voigt::Zero();
    const shape_gradient_matrix<E> g = E::shape_gradients(x);
    const double bm = viscous_modulus(mat.damping_ratio, L::p_wave_modulus(mat.law), mat.density,
                                      smallest_altitude<E>(g));
    const auto l = midstep_velocity_gradient<E>(g, v, dt);
    return viscous_stress(strain_increment<D>(l, 1.0), bm, 1.0);
  }

 private:
  /// Node → (element, local node) incidence in ascending element order, so that the gather sums
  /// in the same order on any number of threads.
  void build_incidence() {
    const index n = nodes.size();
    incidence_offset_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (const auto& conn : elements.nodes)
      for (index id : conn) ++incidence_offset_[id + 1];
    for (index i = 0; i < n; ++i) incidence_offset_[i + 1] += incidence_offset_[i];
    incidence_.assign(static_cast<std::size_t>(incidence_offset_[n]), 0);
    std::vector<index> fill(incidence_offset_.begin(), incidence_offset_.end() - 1);
    for (index e = 0; e < elements.size(); ++e)
      for (int k = 0; k < E::nodes; ++k)
        incidence_[fill[elements.nodes[e][k]]++] = e * E::nodes + k;
  }

  std::vector<nodal_forces<E>> element_forces_;
  std::vector<double> current_volume_;
  std::vector<index> incidence_offset_, incidence_;
};

}  // namespace bpcm
