#pragma once
/// \file
/// Applying a particle–block contact force: the force acts on the particle at the contact point
/// (giving it a torque about its centre), and its reaction is spread on the block feature's
/// nodes with the narrow-phase weights. The weights sum to 1 (linear momentum is conserved) and
/// reproduce the contact point, Σ w_k x_k = c (so Σ x_k × (−w_k F) = −c × F cancels the moment
/// of F about the origin and angular momentum is conserved too).

#include <array>

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/particle/particle_store.hpp"

namespace bpcm {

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

/// `force` acts on particle b and its reaction on particle a, both at `point`.
}  // namespace bpcm
