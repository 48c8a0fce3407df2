#pragma once
/// \file
/// A plain simplex mesh (tri3 in 2D, tet4 in 3D) as produced by the meshers and readers, and the
/// extraction of its free facets: the boundary edges (2D) or triangles (3D) that particles and
/// other blocks can touch.

#include <algorithm>
#include <array>
#include <map>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

template <int D>
struct simplex_mesh {
  static constexpr int dim = D;
  static constexpr int cell_nodes = D + 1;
  std::vector<vec<D>> nodes;
  std::vector<std::array<index, D + 1>> cells;
  /// Region (physical group) of each cell; empty means every cell is in region 0.
  std::vector<int> cell_region;

  int region(index cell) const { return cell_region.empty() ? 0 : cell_region[cell]; }
};

/// A boundary facet of a simplex mesh: the D nodes of the edge (2D) or triangle (3D), the cell
/// it belongs to. Node order encodes the outward side (see free_facets()).
template <int D>
struct facet {
  std::array<index, D> nodes;
  index cell;
};

/// Local node numbers of facet f of a simplex (the facet opposite local node f).
template <int D>
constexpr std::array<int, D> facet_local_nodes(int f) {
  std::array<int, D> out{};
  int k = 0;
  for (int i = 0; i <= D; ++i)
    if (i != f) out[k++] = i;
  return out;
}

/// Facets that belong to exactly one live cell. `alive` (optional, one flag per cell) excludes
/// deleted cells, so faces opened by element deletion become free. Facet node order is chosen so
/// that the normal of (n0→n1) rotated clockwise (2D) or (n1−n0)×(n2−n0) (3D) points outward.
template <int D>
std::vector<facet<D>> free_facets(const std::vector<vec<D>>& nodes,
                                  const std::vector<std::array<index, D + 1>>& cells,
                                  const std::vector<char>* alive = nullptr) {
  std::map<std::array<index, D>, std::pair<int, facet<D>>> seen;
  for (index c = 0; c < static_cast<index>(cells.size()); ++c) {
    if (alive && !(*alive)[c]) continue;
    for (int f = 0; f <= D; ++f) {
      const auto local = facet_local_nodes<D>(f);
      facet<D> fc{{}, c};
      for (int k = 0; k < D; ++k) fc.nodes[k] = cells[c][local[k]];
      // Orient outward: the node opposite the facet must lie on the inner side.
      const vec<D>& opposite = nodes[cells[c][f]];
      const vec<D>& p0 = nodes[fc.nodes[0]];
      vec<D> n;
      if constexpr (D == 2) {
        const vec<D> t = nodes[fc.nodes[1]] - p0;
        n = vec<D>(t.y(), -t.x());
      } else {
        n = (nodes[fc.nodes[1]] - p0).cross(nodes[fc.nodes[2]] - p0);
      }
      if (n.dot(opposite - p0) > 0.0) std::swap(fc.nodes[0], fc.nodes[1]);
      auto key = fc.nodes;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = seen.try_emplace(key, 1, fc);
      if (!inserted) ++it->second.first;
    }
  }
  std::vector<facet<D>> out;
  for (const auto& [key, entry] : seen)
    if (entry.first == 1) out.push_back(entry.second);
  std::sort(out.begin(), out.end(), [](const facet<D>& a, const facet<D>& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.nodes < b.nodes;
  });
  return out;
}

/// Outward unit normal of a facet whose nodes are ordered as free_facets() orders them.
template <int D>
vec<D> facet_normal(const std::vector<vec<D>>& nodes, const facet<D>& f) {
  const vec<D>& p0 = nodes[f.nodes[0]];
  if constexpr (D == 2) {
    const vec<D> t = nodes[f.nodes[1]] - p0;
    return vec<D>(t.y(), -t.x()).normalized();
  } else {
    return (nodes[f.nodes[1]] - p0).cross(nodes[f.nodes[2]] - p0).normalized();
  }
}

}  // namespace bpcm
