#pragma once
/// \file
/// The reference broad phase: every particle pair and every particle–facet pair is tested,
/// O(N² + N·M). It defines what a correct broad phase returns (detect/candidates.hpp) and is
/// what the property tests compare `pocm` against; use it only for small scenes.

#include <cmath>
#include <span>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

namespace detail {
template <int D>
void check_broad_phase_input(std::span<const vec<D>> centres, std::span<const double> radii,
                             double margin) {
  require(centres.size() == radii.size(), "broad phase: ", centres.size(), " centres but ",
          radii.size(), " radii");
  require(std::isfinite(margin) && margin >= 0.0, "broad phase: margin must be >= 0, got ", margin);
  for (std::size_t i = 0; i < centres.size(); ++i)
    require(centres[i].allFinite() && std::isfinite(radii[i]) && radii[i] > 0.0,
            "broad phase: particle ", i, " has centre (", centres[i].transpose(), ") radius ",
            radii[i]);
}
}  // namespace detail

struct brute_force {
  template <int D>
  void find(span_of<vec<D>> centres, span_of<double> radii, span_of<aabb<D>> facet_boxes,
            double margin, candidate_pairs<D>& out) const {
    detail::check_broad_phase_input<D>(centres, radii, margin);
    out.clear();
    const index n = static_cast<index>(centres.size());
    const index m = static_cast<index>(facet_boxes.size());
    std::vector<aabb<D>> boxes(centres.size());
    for (index i = 0; i < n; ++i) boxes[i] = particle_box<D>(centres[i], radii[i], margin);
    for (index i = 0; i < n; ++i) {
      for (auto it = boxes.begin() + i + 1; it != boxes.end(); ++it)
        if (boxes[i].overlaps(*it))
          out.particle_particle.emplace_back(i, static_cast<index>(it - boxes.begin()));
      for (index f = 0; f < m; ++f)
        if (boxes[i].overlaps(facet_boxes[f])) out.particle_facet.emplace_back(i, f);
    }
  }
};

static_assert(broad_phase<brute_force, 2> && broad_phase<brute_force, 3>);

}  // namespace bpcm
