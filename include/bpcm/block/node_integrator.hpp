#pragma once
/// \file
/// Central-difference (leap-frog) update of block nodes (docs/theory.md §2.2):
///   v^{n+1/2} = v^{n−1/2} + Δt · damp(F^n, v^{n−1/2}) / m,   x^{n+1} = x^n + Δt v^{n+1/2}.
/// Components with a prescribed velocity take it instead (fixed nodes, rollers, platens).
/// `kick` scales the velocity update: ½ on the first step from rest (v^{½} = v^0 + ½Δt a^0), so
/// that a body released at rest under a constant force follows s = ½at² exactly.

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/parallel.hpp"

namespace bpcm {

template <int D, damping_policy Damping>
void leapfrog_nodes(node_store<D>& n, const Damping& damping, double dt, double kick = 1.0) {
  const index count = n.size();
  BPCM_PARALLEL_FOR(count)
  for (index i = 0; i < count; ++i) {
    const double m = n.m[i];
    for (int k = 0; k < D; ++k) {
      if (n.is_fixed(i, k)) {
        n.v[i][k] = n.v_prescribed[i][k];
      } else if (m > 0.0) {
        n.v[i][k] += kick * dt * damping.damp(n.f[i][k], n.v[i][k]) / m;
      }
    }
    n.x[i] += dt * n.v[i];
  }
}

}  // namespace bpcm
