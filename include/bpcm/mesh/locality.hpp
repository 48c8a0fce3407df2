#pragma once
/// \file
/// Memory locality of a block mesh: nodes in Morton (Z-curve) order of their coordinates and
/// cells in an order that follows the nodes, so that the element step reads the coordinates and
/// velocities of an element's nodes from nearby cache lines and the node gather reads the element
/// forces of a node from nearby slots. Meshers and readers number nodes and cells in the order
/// of their own algorithms (a Delaunay insertion, a file), which can scatter neighbours across
/// the whole array; a structured mesh is ordered row by row and has long strides between rows.
///
/// The reorder is an explicit step on a `simplex_mesh<D>` before `add_body` / `add_block`:
/// block_system keeps the numbering it is given, because callers hold node and cell ids
/// (boundary sets, monitor points, per-cell data). The returned `mesh_permutation` maps those
/// ids to the new numbering.
///
/// Orientation is preserved exactly: a cell keeps its local node order and only the ids change,
/// so its node coordinates, and hence its signed measure, are the same numbers as before.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/morton.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

/// A renumbering of the nodes and cells of a mesh. `node_order[new] = old` and
/// `new_node[old] = new` (and the same for cells): the first says where a new entry comes from,
/// the second where an old id went.
struct mesh_permutation {
  std::vector<index> node_order, new_node;
  std::vector<index> cell_order, new_cell;

  index node_count() const { return static_cast<index>(node_order.size()); }
  index cell_count() const { return static_cast<index>(cell_order.size()); }

  /// New id of old node `old`.
  index node(index old) const {
    require(old >= 0 && old < node_count(), "mesh_permutation: node ", old,
            " is out of range (the mesh has ", node_count(), " nodes)");
    return new_node[static_cast<std::size_t>(old)];
  }
  /// New id of old cell `old`.
  index cell(index old) const {
    require(old >= 0 && old < cell_count(), "mesh_permutation: cell ", old,
            " is out of range (the mesh has ", cell_count(), " cells)");
    return new_cell[static_cast<std::size_t>(old)];
  }
  /// New ids of a list of old node ids (a boundary set, monitor points), in the list's order.
  std::vector<index> nodes(std::span<const index> old) const {
    std::vector<index> out;
    out.reserve(old.size());
    for (index i : old) out.push_back(node(i));
    return out;
  }
  /// Per-node data (one entry per old node) moved to the new node order.
  template <class T>
  std::vector<T> node_data(const std::vector<T>& old) const {
    return gathered(old, node_order, "node");
  }
  /// Per-cell data (materials, bodies, tags; one entry per old cell) in the new cell order.
  template <class T>
  std::vector<T> cell_data(const std::vector<T>& old) const {
    return gathered(old, cell_order, "cell");
  }

 private:
  template <class T>
  static std::vector<T> gathered(const std::vector<T>& old, const std::vector<index>& order,
                                 const char* what) {
    require(old.size() == order.size(), "mesh_permutation: ", what, " data has ", old.size(),
            " entries for ", order.size(), " ", what, "s");
    std::vector<T> out;
    out.reserve(old.size());
    for (index o : order) out.push_back(old[static_cast<std::size_t>(o)]);
    return out;
  }
};

namespace detail {
/// Inverse of a permutation given as order[new] = old; throws unless it is a bijection of
/// 0…n−1.
inline std::vector<index> inverse_order(const std::vector<index>& order, const char* what) {
  const index n = static_cast<index>(order.size());
  std::vector<index> inverse(order.size(), index{-1});
  for (index i = 0; i < n; ++i) {
    const index o = order[static_cast<std::size_t>(i)];
    require(o >= 0 && o < n, "mesh_permutation: new ", what, " ", i, " comes from ", what, " ", o,
            ", out of range (", n, " ", what, "s)");
    require(inverse[static_cast<std::size_t>(o)] < 0, "mesh_permutation: ", what, " ", o,
            " appears twice (as new ", what, "s ", inverse[static_cast<std::size_t>(o)], " and ", i,
            ")");
    inverse[static_cast<std::size_t>(o)] = i;
  }
  return inverse;
}

/// Morton order at the finest resolution the code holds (spatial_order widens a cell that is
/// too small to the extent / 2^bits): ties are only points that coincide to that resolution.
template <int D>
std::vector<index> finest_morton_order(std::span<const vec<D>> x) {
  return spatial_order<D>(x, std::numeric_limits<double>::min());
}
}  // namespace detail

/// A permutation from explicit orders (order[new] = old); throws unless both are bijections.
inline mesh_permutation make_mesh_permutation(std::vector<index> node_order,
                                              std::vector<index> cell_order) {
  mesh_permutation p;
  p.new_node = detail::inverse_order(node_order, "node");
  p.new_cell = detail::inverse_order(cell_order, "cell");
  p.node_order = std::move(node_order);
  p.cell_order = std::move(cell_order);
  return p;
}

/// What orders the cells once the nodes are in Morton order. By smallest node the element loop
/// walks the node arrays almost monotonically and consecutive elements share nodes; it measured
/// faster than the centroid order on every mesh of bench/bpcm_bench_block.cpp (block_order,
/// docs/performance.md), so it is the default.
enum class cell_order_key {
  smallest_node,  ///< the smallest new id among the cell's nodes (then the next smallest, ...)
  centroid,       ///< Morton code of the cell's centroid
};

namespace detail {
template <int D>
void check_mesh(const simplex_mesh<D>& mesh, const char* who) {
  const index n = static_cast<index>(mesh.nodes.size());
  for (index i = 0; i < n; ++i)
    require(mesh.nodes[static_cast<std::size_t>(i)].allFinite(), who, ": node ", i,
            " has a non-finite position (", mesh.nodes[static_cast<std::size_t>(i)].transpose(),
            ")");
  for (index c = 0; c < static_cast<index>(mesh.cells.size()); ++c)
    for (index id : mesh.cells[static_cast<std::size_t>(c)])
      require(id >= 0 && id < n, who, ": cell ", c, " refers to node ", id, " but the mesh has ", n,
              " nodes");
  require(mesh.cell_region.empty() || mesh.cell_region.size() == mesh.cells.size(), who,
          ": cell_region has ", mesh.cell_region.size(), " entries for ", mesh.cells.size(),
          " cells");
}
}  // namespace detail

/// The locality renumbering of a mesh: nodes in Morton order of their coordinates, cells by
/// `key`. Ties keep the present order, so a mesh that is already in this order gets the
/// identity.
template <int D>
mesh_permutation locality_permutation(const simplex_mesh<D>& mesh,
                                      cell_order_key key = cell_order_key::smallest_node) {
  detail::check_mesh(mesh, "locality_permutation");
  std::vector<index> node_order =
      detail::finest_morton_order<D>(std::span<const vec<D>>(mesh.nodes));
  const std::vector<index> new_node = detail::inverse_order(node_order, "node");
  std::vector<index> cell_order;
  if (key == cell_order_key::centroid) {
    std::vector<vec<D>> centroid;
    centroid.reserve(mesh.cells.size());
    for (const auto& cell : mesh.cells) {
      vec<D> c = vec<D>::Zero();
      for (index id : cell) c += mesh.nodes[static_cast<std::size_t>(id)];
      centroid.push_back(c / static_cast<double>(D + 1));
    }
    cell_order = detail::finest_morton_order<D>(std::span<const vec<D>>(centroid));
  } else {
    // Sorted new ids of each cell, compared lexicographically: cells that share their smallest
    // node are then grouped by their next one.
    std::vector<std::array<index, D + 1>> sorted_ids(mesh.cells.size());
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      for (int k = 0; k <= D; ++k)
        sorted_ids[c][static_cast<std::size_t>(k)] =
            new_node[static_cast<std::size_t>(mesh.cells[c][static_cast<std::size_t>(k)])];
      std::sort(sorted_ids[c].begin(), sorted_ids[c].end());
    }
    cell_order.resize(mesh.cells.size());
    std::iota(cell_order.begin(), cell_order.end(), index{0});
    std::stable_sort(cell_order.begin(), cell_order.end(), [&sorted_ids](index a, index b) {
      return sorted_ids[static_cast<std::size_t>(a)] < sorted_ids[static_cast<std::size_t>(b)];
    });
  }
  return make_mesh_permutation(std::move(node_order), std::move(cell_order));
}

/// The mesh renumbered by `p`: new node i is old node p.node_order[i], new cell j is old cell
/// p.cell_order[j] with its node ids mapped (local order kept, so orientation is unchanged), and
/// cell_region follows its cells.
template <int D>
simplex_mesh<D> permuted(const simplex_mesh<D>& mesh, const mesh_permutation& p) {
  detail::check_mesh(mesh, "permuted");
  require(p.node_count() == static_cast<index>(mesh.nodes.size()) &&
              p.cell_count() == static_cast<index>(mesh.cells.size()),
          "permuted: the permutation is for ", p.node_count(), " nodes and ", p.cell_count(),
          " cells, the mesh has ", mesh.nodes.size(), " and ", mesh.cells.size());
  require(p.new_node.size() == p.node_order.size() && p.new_cell.size() == p.cell_order.size(),
          "permuted: the permutation has no inverse (build it with make_mesh_permutation)");
  simplex_mesh<D> out;
  out.nodes = p.node_data(mesh.nodes);
  out.cells.reserve(mesh.cells.size());
  for (index o : p.cell_order) {
    auto cell = mesh.cells[static_cast<std::size_t>(o)];
    for (index& id : cell) id = p.new_node[static_cast<std::size_t>(id)];
    out.cells.push_back(cell);
  }
  if (!mesh.cell_region.empty()) out.cell_region = p.cell_data(mesh.cell_region);
  return out;
}

/// Renumbers `mesh` in place for locality and returns the permutation, for the caller to map
/// the node and cell ids it holds (`p.nodes(boundary)`, `p.cell_data(materials)`).
template <int D>
mesh_permutation reorder_for_locality(simplex_mesh<D>& mesh,
                                      cell_order_key key = cell_order_key::smallest_node) {
  mesh_permutation p = locality_permutation(mesh, key);
  mesh = permuted(mesh, p);
  return p;
}

}  // namespace bpcm
