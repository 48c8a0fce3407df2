#pragma once
/// \file
/// Axis-aligned bounding boxes, the currency of the broad phase.

#include <limits>

#include "bpcm/core/dimension.hpp"

namespace bpcm {

template <int D>
struct aabb {
  vec<D> lo = vec<D>::Constant(std::numeric_limits<double>::infinity());
  vec<D> hi = vec<D>::Constant(-std::numeric_limits<double>::infinity());

  static aabb around(const vec<D>& centre, double radius) {
    return {(centre.array() - radius).matrix(), (centre.array() + radius).matrix()};
  }
  void expand(const vec<D>& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void inflate(double margin) {
    lo.array() -= margin;
    hi.array() += margin;
  }
  bool empty() const { return (lo.array() > hi.array()).any(); }
  /// Closed-interval overlap test (touching boxes overlap).
  bool overlaps(const aabb& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
};

}  // namespace bpcm
