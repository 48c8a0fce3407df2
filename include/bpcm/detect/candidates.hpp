#pragma once
/// \file
/// What a broad phase hands to the narrow phase: candidate particle–particle and particle–facet
/// pairs, plus the box conventions every broad phase shares so that their outputs agree exactly.
///
/// Box convention (the contract of the `broad_phase` concept, core/concepts.hpp): particle i has
/// the box centre ± (r_i + margin); facet f has the box of its corners (not inflated). A pair is a
/// candidate exactly when the two closed boxes overlap. With a contact tolerance `tol` and a
/// Verlet skin `s` (detect/verlet.hpp) the caller passes margin = tol + s, which keeps every pair
/// that can come within `tol` before the next rebuild (each side moves at most s/2).

#include <algorithm>
#include <array>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "bpcm/core/aabb.hpp"
#include "bpcm/core/dimension.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

/// Candidate pairs in a deterministic order: `particle_particle` holds (i, j) with i < j,
/// `particle_facet` holds (particle, facet); both sorted lexicographically, without duplicates.
template <int D>
struct candidate_pairs {
  std::vector<std::pair<index, index>> particle_particle;
  std::vector<std::pair<index, index>> particle_facet;

  void clear() {
    particle_particle.clear();
    particle_facet.clear();
  }
  friend bool operator==(const candidate_pairs&, const candidate_pairs&) = default;
};

/// A span parameter that takes no part in template argument deduction, so that a std::vector
/// converts to it and D is deduced from another argument.
template <class T>
using span_of = std::type_identity_t<std::span<const T>>;

/// The broad-phase box of a particle: centre ± (radius + margin).
template <int D>
aabb<D> particle_box(const vec<D>& centre, double radius, double margin) {
  return aabb<D>::around(centre, radius + margin);
}

/// The box of a facet's corners.
template <int D>
aabb<D> facet_box(span_of<vec<D>> nodes, const facet<D>& f) {
  aabb<D> box;
  for (index n : f.nodes) box.expand(nodes[n]);
  return box;
}

/// Boxes of all facets, in facet order (the `facet_boxes` argument of a broad phase).
template <int D>
void facet_boxes(span_of<vec<D>> nodes, span_of<facet<D>> facets, std::vector<aabb<D>>& out) {
  out.resize(facets.size());
  for (std::size_t f = 0; f < facets.size(); ++f) out[f] = facet_box<D>(nodes, facets[f]);
}

}  // namespace bpcm
