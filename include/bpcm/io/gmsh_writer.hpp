#pragma once
/// \file
/// Writer for Gmsh `.msh` version 4.1 ASCII files, the inverse of read_gmsh(): one entity of
/// dimension D per region (its physical tag is the region; region 0 gets no physical group),
/// one entity per boundary group, node tags 1…N and cells in mesh order, coordinates with 17
/// significant digits, so that a round trip gives back the same mesh, numbering included.
/// Boundary groups without facets are written as point elements on an entity of the group's
/// dimension.

#include <algorithm>
#include <array>
#include <cstddef>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/gmsh_types.hpp"

namespace bpcm {

/// Writes `mesh` with its regions, the `names` of its physical groups and the boundary `groups`.
template <int D>
void write_gmsh(std::ostream& out, const simplex_mesh<D>& mesh,
                const std::vector<gmsh_physical_name>& names = {},
                const std::vector<gmsh_group<D>>& groups = {}) {
  static_assert(D == 2 || D == 3, "bpcm: write_gmsh<D> needs D = 2 or 3");
  const auto node_count = static_cast<index>(mesh.nodes.size());
  require(mesh.cell_region.empty() || mesh.cell_region.size() == mesh.cells.size(),
          "write_gmsh: cell_region has ", mesh.cell_region.size(), " entries for ",
          mesh.cells.size(), " cells");
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    for (index n : mesh.cells[c])
      require(n >= 0 && n < node_count, "write_gmsh: cell ", c, " refers to node ", n, " of ",
              node_count);
    require(mesh.region(static_cast<index>(c)) >= 0, "write_gmsh: cell ", c,
            " has negative region ", mesh.region(static_cast<index>(c)),
            " (physical tags are positive)");
  }
  for (const auto& g : groups) {
    require(g.dim >= 0 && g.dim < D && g.tag > 0, "write_gmsh: boundary group '", g.name,
            "' needs 0 <= dim < ", D, " and a positive tag, got dim ", g.dim, " tag ", g.tag);
    require(g.facets.empty() || g.dim == D - 1, "write_gmsh: boundary group '", g.name,
            "' of dimension ", g.dim, " cannot hold facets");
    for (index n : g.nodes)
      require(n >= 0 && n < node_count, "write_gmsh: boundary group '", g.name, "' refers to node ",
              n, " of ", node_count);
  }

  // Cells grouped by region, in increasing region order; one entity each.
  std::map<int, std::vector<std::size_t>> by_region;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    by_region[mesh.region(static_cast<index>(c))].push_back(c);

  out.precision(std::numeric_limits<double>::max_digits10);
  auto coord = [&](index n, int k) { return k < D ? mesh.nodes[n][k] : 0.0; };
  auto bbox = [&](const std::vector<index>& nodes) {
    std::array<double, 6> b{0, 0, 0, 0, 0, 0};
    bool first = true;
    for (index n : nodes)
      for (int k = 0; k < 3; ++k) {
        const double x = coord(n, k);
        b[k] = first ? x : std::min(b[k], x);
        b[k + 3] = first ? x : std::max(b[k + 3], x);
        if (k == 2) first = false;
      }
    for (double v : b) out << v << ' ';
  };

  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  if (!names.empty()) {
    out << "$PhysicalNames\n" << names.size() << '\n';
    for (const auto& p : names) out << p.dim << ' ' << p.tag << " \"" << p.name << "\"\n";
    out << "$EndPhysicalNames\n";
  }

  // Entities: group g of dimension d gets tag g+1 among the entities of dimension d; regions
  // get tags 1… among the D-dimensional entities.
  std::array<int, 4> per_dim{0, 0, 0, 0};
  std::vector<int> group_entity(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) group_entity[g] = ++per_dim[groups[g].dim];
  per_dim[D] = static_cast<int>(by_region.size());
  out << "$Entities\n"
      << per_dim[0] << ' ' << per_dim[1] << ' ' << per_dim[2] << ' ' << per_dim[3] << '\n';
  for (int d = 0; d < D; ++d)
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if (groups[g].dim != d) continue;
      out << group_entity[g] << ' ';
      if (d == 0) {
        // A point entity has one position; a group of several nodes is still one entity here.
        const index n = groups[g].nodes.empty() ? no_index : groups[g].nodes.front();
        for (int k = 0; k < 3; ++k) out << (n == no_index ? 0.0 : coord(n, k)) << ' ';
        out << "1 " << groups[g].tag << '\n';
      } else {
        bbox(groups[g].nodes);
        out << "1 " << groups[g].tag << " 0\n";
      }
    }
  int entity = 0;
  for (const auto& [region, cells] : by_region) {
    std::vector<index> nodes;
    for (std::size_t c : cells)
      nodes.insert(nodes.end(), mesh.cells[c].begin(), mesh.cells[c].end());
    out << ++entity << ' ';
    bbox(nodes);
    if (region > 0)
      out << "1 " << region << " 0\n";
    else
      out << "0 0\n";
  }
  out << "$EndEntities\n";

  // All nodes in one block on the first D-dimensional entity.
  out << "$Nodes\n1 " << node_count << ' ' << (node_count > 0 ? 1 : 0) << ' ' << node_count << '\n';
  out << D << ' ' << 1 << " 0 " << node_count << '\n';
  for (index n = 0; n < node_count; ++n) out << n + 1 << '\n';
  for (index n = 0; n < node_count; ++n)
    out << coord(n, 0) << ' ' << coord(n, 1) << ' ' << coord(n, 2) << '\n';
  out << "$EndNodes\n";

  // Elements: boundary groups first (facets, or the nodes as points), then the cells.
  std::size_t element_count = mesh.cells.size();
  for (const auto& g : groups) element_count += g.facets.empty() ? g.nodes.size() : g.facets.size();
  std::size_t blocks = groups.size();
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    if (c == 0 || mesh.region(static_cast<index>(c)) != mesh.region(static_cast<index>(c - 1)))
      ++blocks;
  out << "$Elements\n"
      << blocks << ' ' << element_count << ' ' << (element_count > 0 ? 1 : 0) << ' '
      << element_count << '\n';
  std::size_t tag = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& grp = groups[g];
    if (!grp.facets.empty()) {
      out << grp.dim << ' ' << group_entity[g] << ' ' << (D == 2 ? 1 : 2) << ' '
          << grp.facets.size() << '\n';
      for (const auto& f : grp.facets) {
        out << ++tag;
        for (index n : f) out << ' ' << n + 1;
        out << '\n';
      }
    } else {
      out << grp.dim << ' ' << group_entity[g] << " 15 " << grp.nodes.size() << '\n';
      for (index n : grp.nodes) out << ++tag << ' ' << n + 1 << '\n';
    }
  }
  // Cells in mesh order, one block per run of equal regions, so that reading back keeps the
  // cell numbering.
  std::map<int, int> entity_of_region;
  for (const auto& [region, cells] : by_region)
    entity_of_region.emplace(region, static_cast<int>(entity_of_region.size()) + 1);
  for (std::size_t c = 0; c < mesh.cells.size();) {
    const int region = mesh.region(static_cast<index>(c));
    std::size_t end = c;
    while (end < mesh.cells.size() && mesh.region(static_cast<index>(end)) == region) ++end;
    out << D << ' ' << entity_of_region[region] << ' ' << (D == 2 ? 2 : 4) << ' ' << end - c
        << '\n';
    for (; c < end; ++c) {
      out << ++tag;
      for (index n : mesh.cells[c]) out << ' ' << n + 1;
      out << '\n';
    }
  }
  out << "$EndElements\n";
  require(out.good(), "write_gmsh: writing the mesh failed");
}

/// Writes a mesh read by read_gmsh() back, with its physical names and boundary groups.
template <int D>
void write_gmsh(std::ostream& out, const gmsh_mesh<D>& m) {
  write_gmsh<D>(out, m.mesh, m.physical_names, m.groups);
}

/// Writes `mesh` to the file at `path`.
template <int D>
void write_gmsh(const std::string& path, const simplex_mesh<D>& mesh,
                const std::vector<gmsh_physical_name>& names = {},
                const std::vector<gmsh_group<D>>& groups = {}) {
  std::ofstream out(path);
  require(out.good(), "cannot open '", path, "' for writing");
  write_gmsh<D>(out, mesh, names, groups);
}

}  // namespace bpcm
