#pragma once
/// \file
/// Morton (Z-curve) order of points: grid cells of a given edge numbered by interleaving the
/// bits of their integer coordinates, so that points close in space get close numbers. Used
/// for the memory locality of particle stores (solve/spatial_sort.hpp) and of block meshes
/// (mesh/locality.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

namespace detail {
/// Spreads the low 21 bits of v so that two zero bits follow each (3D), or the low 32 bits with
/// one zero bit after each (2D).
inline std::uint64_t spread_bits(std::uint64_t v, int dims) {
  if (dims == 2) {
    v &= 0xffffffffULL;
    v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
    v = (v | (v << 2)) & 0x3333333333333333ULL;
    v = (v | (v << 1)) & 0x5555555555555555ULL;
    return v;
  }
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}
}  // namespace detail

/// The store order that sorts particles by the Morton code of their cell (edge `cell`):
/// order[new] = old. Ties (one cell) keep their present order, so a sorted store stays as it is.
template <int D>
std::vector<index> spatial_order(std::span<const vec<D>> x, double cell) {
  require(std::isfinite(cell) && cell > 0.0, "spatial_order: cell size must be positive, got ",
          cell);
  std::vector<index> order(x.size());
  std::iota(order.begin(), order.end(), index{0});
  if (x.empty()) return order;
  vec<D> lo = x[0], hi = x[0];
  for (const vec<D>& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  constexpr int bits = D == 2 ? 32 : 21;
  const double max_cell = static_cast<double>((std::uint64_t{1} << bits) - 1);
  // Cells coarser than asked when the extent would need more than `bits` bits per axis.
  double h = cell;
  for (int k = 0; k < D; ++k) h = std::max(h, (hi[k] - lo[k]) / max_cell);
  std::vector<std::uint64_t> key(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::uint64_t code = 0;
    for (int k = 0; k < D; ++k) {
      const double c = std::clamp(std::floor((x[i][k] - lo[k]) / h), 0.0, max_cell);
      code |= detail::spread_bits(static_cast<std::uint64_t>(c), D) << k;
    }
    key[i] = code;
  }
  std::stable_sort(order.begin(), order.end(), [&key](index a, index b) {
    return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)];
  });
  return order;
}

}  // namespace bpcm
