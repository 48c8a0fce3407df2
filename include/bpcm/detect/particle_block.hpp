#pragma once
/// \file
/// Particle–block contacts from particle–facet candidates: the narrow phase of the paper's §2
/// (Eqs. 1–10, geometry/narrow_phase.hpp) applied to the free facets, plus the rule that turns
/// per-facet hits into one contact per particle–block pair.
///
/// A block is a cell (element) of the block mesh. A particle near an edge or vertex sees the same
/// feature through several free facets (of one cell or of several cells sharing it); counting
/// each would apply the force two or more times. The rule, per particle:
///  1. every candidate facet gives its closest touched feature (particle_facet);
///  2. an edge or face hit whose normal points into the block (normal · facet outward normal
///     < 0) is rejected: the particle is behind that facet, the feature that faces it is another;
///  3. the remaining hits are sorted by gap, ties by feature key (node count, then the sorted
///     global node ids), then by facet index;
///  4. in that order a hit is accepted unless (a) its cell already has an accepted hit (one
///     contact per particle–block pair, on the closest feature), (b) its feature is the same as an
///     accepted one (a vertex or edge shared by several facets or cells), or (c) its feature is a
///     sub-feature of (its nodes are a subset of) the facet of an accepted, closer hit.
/// So a convex corner gives one contact, a concave corner (two cells meeting at a reflex angle)
/// gives one per facet touched, and a vertex shared by many cells gives one.
///
/// One exception, for the detection right after a replacement (paper Eq. 30): a vertex or edge
/// hit on a side of the replaced element (`own_side(particle, facet)`) that the particle faces
/// is not dropped by (c). The side's nearest point to a particle in the hole can be a vertex of
/// another, nearer side (an obtuse corner); the side still passes its stress through its own
/// cell, and that contact is the only one with that cell.

#include <algorithm>
#include <array>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/geometry/narrow_phase.hpp"

namespace bpcm {

/// One particle–block contact: the facet and cell it was found on, the narrow-phase hit, and the
/// global node ids that `hit.weights` belong to (`nodes[k]` for k < hit.node_count, the rest
/// no_index).
template <int D>
struct particle_block_contact {
  index particle;
  index facet;
  index cell;
  feature_hit<D> hit;
  std::array<index, 3> nodes;
};

/// Outward unit normal of a facet from its corners, ordered as free_facets() orders them.
template <int D>
vec<D> facet_outward_normal(const std::array<vec<D>, D>& corners) {
  if constexpr (D == 2) {
    const vec<D> t = corners[1] - corners[0];
    return vec<D>(t.y(), -t.x()).normalized();
  } else {
    return (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalized();
  }
}

namespace detail {
/// A hit with what the dedup rule needs: the feature's sorted global node ids (padded with
/// no_index) and its facet.
template <int D>
struct ranked_hit {
  particle_block_contact<D> contact;
  std::array<index, 3> key;
  bool own_side = false;  ///< a feature of a side the particle faces, kept past rule 4c
};

template <int D>
bool key_less(const ranked_hit<D>& a, const ranked_hit<D>& b) {
  if (a.contact.hit.gap != b.contact.hit.gap) return a.contact.hit.gap < b.contact.hit.gap;
  if (a.contact.hit.node_count != b.contact.hit.node_count)
    return a.contact.hit.node_count < b.contact.hit.node_count;
  if (a.key != b.key) return a.key < b.key;
  return (a.contact.facet) < (b.contact.facet);
}

/// Stable insertion sort: a particle sees a handful of facets, and std::sort's heap fallback
/// trips GCC 12's -Warray-bounds when the length is known to be tiny.
template <class It, class Less>
void small_sort(It first, It last, Less less) {
  for (It i = first; i != last; ++i)
    for (It j = i; j != first && less(*j, *(j - 1)); --j) std::iter_swap(j, j - 1);
}

/// True when every node of the feature `key` (node_count of them) is a node of facet `f`.
template <int D>
bool feature_in_facet(const std::array<index, 3>& key, int node_count, const facet<D>& f) {
  for (int k = 0; k < node_count; ++k)
    if (std::find(f.nodes.begin(), f.nodes.end(), key[k]) == f.nodes.end()) return false;
  return true;
}
}  // namespace detail

namespace detail {
/// The contacts of the particles of candidates [begin, end) (whole particles), appended to out.
template <int D, class OwnSide>
void particle_block_range(span_of<vec<D>> centres, span_of<double> radii, span_of<vec<D>> nodes,
                          span_of<facet<D>> facets, span_of<std::pair<index, index>> candidates,
                          std::size_t first, std::size_t last, double tol,
                          std::vector<particle_block_contact<D>>& out, const OwnSide& own_side) {
  std::vector<ranked_hit<D>> hits;
  std::vector<std::size_t> accepted;
  for (std::size_t begin = first; begin < last;) {
    const index p = candidates[begin].first;
    std::size_t end = begin;
    while (end < last && candidates[end].first == p) ++end;
    hits.clear();
    for (std::size_t c = begin; c < end; ++c) {
      const index fi = candidates[c].second;
      const facet<D>& f = facets[fi];
      std::array<vec<D>, D> corners;
      for (int k = 0; k < D; ++k) corners[k] = nodes[f.nodes[k]];
      const vec<D> outward = facet_outward_normal<D>(corners);
      auto hit = particle_facet<D>(centres[p], radii[p], corners, tol, outward);
      if (!hit) continue;
      // Rule 2: the particle is behind this facet (edge and face hits only; a vertex normal is
      // radial and the vertex is shared with facets that do face the particle).
      if (hit->kind != feature_kind::point && hit->normal.dot(outward) < 0.0) continue;
      ranked_hit<D> r{
          {p, fi, f.cell, *hit, {no_index, no_index, no_index}},
          {no_index, no_index, no_index},
          hit->node_count < D && own_side(p, fi) && (centres[p] - corners[0]).dot(outward) > 0.0};
      for (int k = 0; k < hit->node_count; ++k) r.contact.nodes[k] = f.nodes[hit->local[k]];
      r.key = r.contact.nodes;
      small_sort(r.key.begin(), r.key.begin() + hit->node_count, std::less<>{});
      hits.push_back(r);
    }
    small_sort(hits.begin(), hits.end(), key_less<D>);
    accepted.clear();
    for (std::size_t h = 0; h < hits.size(); ++h) {
      const auto& cand = hits[h];
      bool keep = true;
      for (std::size_t a : accepted) {
        const auto& acc = hits[a];
        if (acc.contact.cell == cand.contact.cell ||                       // rule 4a
            (acc.contact.hit.node_count == cand.contact.hit.node_count &&  // rule 4b
             acc.key == cand.key) ||
            (!cand.own_side &&
             feature_in_facet<D>(cand.key, cand.contact.hit.node_count,  // rule 4c
                                 facets[acc.contact.facet]))) {
          keep = false;
          break;
        }
      }
      if (keep) accepted.push_back(h);
    }
    small_sort(accepted.begin(), accepted.end(), [&hits](std::size_t a, std::size_t b) {
      return (hits[a].contact.facet) < (hits[b].contact.facet);
    });
    for (std::size_t a : accepted) out.push_back(hits[a].contact);
    begin = end;
  }
}
}  // namespace detail

/// Candidates per work slice of particle_block_contacts (cut at the next particle boundary).
inline constexpr std::size_t particle_block_slice = 2048;

/// Contacts between particles and the free facets of the block mesh, from particle–facet
/// candidates sorted by particle (as every broad phase returns them). Appends nothing for a
/// candidate that does not touch within `tol` (Eq. 2). Output sorted by (particle, facet).
/// The candidates are checked first; then slices of whole particles run on threads and are
/// joined in order, so the output is the same for any thread count.
/// No facet is a side whose features are kept past rule 4c (every detection but the one after a
/// replacement).
struct no_own_sides {
  bool operator()(index, index) const { return false; }
};

template <int D, class OwnSide = no_own_sides>
void particle_block_contacts(span_of<vec<D>> centres, span_of<double> radii, span_of<vec<D>> nodes,
                             span_of<facet<D>> facets, span_of<std::pair<index, index>> candidates,
                             double tol, std::vector<particle_block_contact<D>>& out,
                             const OwnSide& own_side = {}) {
  out.clear();
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const auto [p, fi] = candidates[c];
    require(p >= 0 && static_cast<std::size_t>(p) < centres.size(),
            "particle_block_contacts: candidate particle ", p, " out of range");
    require(c == 0 || candidates[c - 1].first <= p,
            "particle_block_contacts: candidates are not sorted by particle (",
            c == 0 ? p : candidates[c - 1].first, " before ", p, ")");
    require(fi >= 0 && static_cast<std::size_t>(fi) < facets.size(),
            "particle_block_contacts: candidate facet ", fi, " out of range");
  }
  std::vector<std::size_t> cuts{0};
  while (cuts.back() < candidates.size()) {
    std::size_t cut = std::min(candidates.size(), cuts.back() + particle_block_slice);
    while (cut < candidates.size() && candidates[cut].first == candidates[cut - 1].first) ++cut;
    cuts.push_back(cut);
  }
  const auto slices = static_cast<std::ptrdiff_t>(cuts.size()) - 1;
  if (slices <= 1) {
    detail::particle_block_range<D>(centres, radii, nodes, facets, candidates, 0, candidates.size(),
                                    tol, out, own_side);
    return;
  }
  std::vector<std::vector<particle_block_contact<D>>> parts(static_cast<std::size_t>(slices));
  BPCM_PARALLEL_FOR_DYNAMIC(static_cast<std::ptrdiff_t>(candidates.size()))
  for (std::ptrdiff_t k = 0; k < slices; ++k)
    detail::particle_block_range<D>(
        centres, radii, nodes, facets, candidates, cuts[static_cast<std::size_t>(k)],
        cuts[static_cast<std::size_t>(k) + 1], tol, parts[static_cast<std::size_t>(k)], own_side);
  for (const auto& part : parts) out.insert(out.end(), part.begin(), part.end());
}

}  // namespace bpcm
