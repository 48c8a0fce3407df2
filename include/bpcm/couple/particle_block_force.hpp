#pragma once
/// \file
/// Applying a particle–block contact force: the force acts on the particle at the contact point
/// (giving it a torque about its centre), and its reaction is spread on the block feature's
/// nodes with the narrow-phase weights. The weights sum to 1 (linear momentum is conserved) and
/// reproduce the contact point, Σ w_k x_k = c (so Σ x_k × (−w_k F) = −c × F cancels the moment
/// of F about the origin and angular momentum is conserved too).

#include <array>
#include <cmath>

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/particle/particle_store.hpp"

namespace bpcm {

/// The rigid rotation of a block facet's nodes about their centroid c: the inertia-like
/// J = Σ (|r_a|² I − r_a r_aᵀ) (2D: Σ |r_a|²) and the moment L = Σ r_a × (v_a − v̄), r_a = x_a − c.
/// A couple M spread as nodal forces f_a = w × r_a with J w = M has no net force and moment M,
/// and its power Σ f_a·v_a = M·ω with ω = J⁻¹L: the spin of the facet and the couple on it
/// belong together, so a rolling couple between a particle and a facet does work M·(ω_p − ω)
/// only (a rigidly turning pair does none).
template <int D>
struct facet_rotation {
  mat<D> j_inverse;  ///< 2D: (1/Σ|r|²) I, only its (0, 0) entry used
  std::array<vec<D>, D> arm;
  bool valid = false;

  facet_rotation() = default;
  facet_rotation(const node_store<D>& nodes, const std::array<index, D>& facet_nodes) {
    vec<D> c = vec<D>::Zero();
    for (int a = 0; a < D; ++a) c += nodes.x[facet_nodes[a]];
    c /= D;
    mat<D> j = mat<D>::Zero();
    double s = 0.0;
    for (int a = 0; a < D; ++a) {
      arm[a] = nodes.x[facet_nodes[a]] - c;
      s += arm[a].squaredNorm();
      j -= arm[a] * arm[a].transpose();
    }
    j += s * mat<D>::Identity();
    if constexpr (D == 2) {
      valid = s > 0.0;
      j_inverse = valid ? (mat<D>::Identity() / s).eval() : mat<D>::Zero();
    } else {
      const double det = j.determinant();
      valid = std::abs(det) > 1e-12 * s * s * s;
      j_inverse = valid ? j.inverse().eval() : mat<D>::Zero();
    }
  }

  /// ω = J⁻¹ L of the nodes' half-step velocities.
  angular<D> spin(const node_store<D>& nodes, const std::array<index, D>& facet_nodes) const {
    vec<D> mean = vec<D>::Zero();
    for (int a = 0; a < D; ++a) mean += nodes.v[facet_nodes[a]];
    mean /= D;
    angular<D> l = dimension<D>::zero_angular();
    for (int a = 0; a < D; ++a)
      l += dimension<D>::torque(arm[a], (nodes.v[facet_nodes[a]] - mean).eval());
    if constexpr (D == 2) {
      return j_inverse(0, 0) * l;
    } else {
      return j_inverse * l;
    }
  }

  /// Adds the couple `m` to the facet's nodes as the forces w × r_a, J w = m.
  void apply(node_store<D>& nodes, const std::array<index, D>& facet_nodes,
             const angular<D>& m) const {
    if (!valid) return;
    if constexpr (D == 2) {
      const double w = j_inverse(0, 0) * m;
      for (int a = 0; a < D; ++a) nodes.f[facet_nodes[a]] += dimension<D>::spin_velocity(w, arm[a]);
    } else {
      const vec<D> w = j_inverse * m;
      for (int a = 0; a < D; ++a) nodes.f[facet_nodes[a]] += dimension<D>::spin_velocity(w, arm[a]);
    }
  }
};

/// `force` acts on particle p at `point`; its reaction −force goes to nodes `nodes[k]` with
/// weights `weights[k]`, k < node_count (as in particle_block_contact of
/// detect/particle_block.hpp).
template <int D>
void apply_particle_block_force(particle_store<D>& particles, index p, node_store<D>& block_nodes,
                                const std::array<index, 3>& nodes,
                                const std::array<double, 3>& weights, int node_count,
                                const vec<D>& point, const vec<D>& force) {
  particles.f[p] += force;
  particles.torque[p] += dimension<D>::torque(point - particles.x[p], force);
  for (int k = 0; k < node_count; ++k) block_nodes.f[nodes[k]] -= weights[k] * force;
}

/// The reaction of one particle–block contact on the block nodes, as it is added: −w_k F on the
/// feature's nodes, then the reaction couple of the law's torque on the facet (through the
/// facet's rotation at the contact's evaluation). A value of its own, so that a decomposed run
/// can add the reactions of every rank's contacts in the one-rank order with the very operations
/// one rank performs (mpi/distributed_dem.hpp).
template <int D>
struct block_reaction {
  contact_key key;
  std::array<index, 3> nodes{no_index, no_index, no_index};
  std::array<double, 3> weights{0.0, 0.0, 0.0};
  int node_count = 0;
  vec<D> force = vec<D>::Zero();  ///< the force on the particle
  bool has_couple = false;
  angular<D> couple = dimension<D>::zero_angular();  ///< on the facet: −(the particle's torque)
  std::array<index, D> facet_nodes{};
  facet_rotation<D> rotation;  ///< valid where has_couple

  void add_to(node_store<D>& block_nodes) const {
    for (int k = 0; k < node_count; ++k) block_nodes.f[nodes[k]] -= weights[k] * force;
    if (has_couple) rotation.apply(block_nodes, facet_nodes, couple);
  }
};

/// The rate of one particle–block spring on one block node in the stable-step bound,
/// Σ 2 w k / m (particle_phase::add_springs); `j` is the node's place in its contact.
struct node_spring_rate {
  contact_key key;
  int j = 0;
  index node = no_index;
  double rate = 0.0;
};

}  // namespace bpcm
