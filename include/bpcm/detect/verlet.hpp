#pragma once
/// \file
/// Verlet skin: broad-phase candidates found with margin tol + skin stay valid until some
/// particle centre or block node has moved more than skin/2 since they were found. Two bodies
/// each moving at most skin/2 close their distance by at most skin, which the margin covers
/// (detect/candidates.hpp), so the narrow phase on the reused candidates finds exactly the
/// contacts a fresh broad phase would find.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

template <int D>
class verlet_skin {
 public:
  explicit verlet_skin(double skin = 0.0) : skin_(skin) {
    require(std::isfinite(skin) && skin >= 0.0, "verlet_skin: skin must be >= 0, got ", skin);
  }

  double skin() const { return skin_; }
  /// The broad-phase margin that makes reuse safe for contact tolerance `tol`.
  double margin(double tol) const { return tol + skin_; }

  /// True when the candidates must be rebuilt: never built, invalidated, the number of particles
  /// or nodes changed, or one of them moved more than skin/2 since the last rebuild.
  bool needs_rebuild(span_of<vec<D>> particles, span_of<vec<D>> nodes) const {
    if (!valid_ || particles.size() != particles_.size() || nodes.size() != nodes_.size())
      return true;
    const double limit2 = 0.25 * skin_ * skin_;
    return moved_beyond(particles, particles_, limit2) || moved_beyond(nodes, nodes_, limit2);
  }

  /// Records the positions at which the candidates were just rebuilt.
  void rebuilt(span_of<vec<D>> particles, span_of<vec<D>> nodes) {
    particles_.assign(particles.begin(), particles.end());
    nodes_.assign(nodes.begin(), nodes.end());
    valid_ = true;
  }

  /// Forces a rebuild at the next check: the facets changed (an element was deleted), particles
  /// were added or removed, or radii changed.
  void invalidate() { valid_ = false; }

 private:
  static bool moved_beyond(span_of<vec<D>> now, const std::vector<vec<D>>& then, double limit2) {
    for (std::size_t i = 0; i < now.size(); ++i)
      if ((now[i] - then[i]).squaredNorm() > limit2) return true;
    return false;
  }

  double skin_;
  bool valid_ = false;
  std::vector<vec<D>> particles_;
  std::vector<vec<D>> nodes_;
};

}  // namespace bpcm
