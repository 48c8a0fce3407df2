#pragma once
/// \file
/// Particle–particle contacts (disc–disc, sphere–sphere) from broad-phase candidates.

#include <span>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/geometry/narrow_phase.hpp"

namespace bpcm {

/// A contact between particles a < b; `hit.normal` points from a to b.
template <int D>
struct particle_pair_contact {
  index a;
  index b;
  pair_hit<D> hit;
};

/// Keeps the candidates that touch within `tol` (gap ≤ tol), in candidate order.
template <int D>
void particle_pair_contacts(span_of<vec<D>> centres, span_of<double> radii,
                            span_of<std::pair<index, index>> candidates, double tol,
                            std::vector<particle_pair_contact<D>>& out) {
  out.clear();
  const auto n = static_cast<index>(centres.size());
  for (const auto& [a, b] : candidates) {
    require(a >= 0 && a < b && b < n, "particle_pair_contacts: bad candidate (", a, ", ", b,
            ") for ", n, " particles");
    if (auto hit = particle_particle<D>(centres[a], radii[a], centres[b], radii[b], tol))
      out.push_back({a, b, *hit});
  }
}

}  // namespace bpcm
