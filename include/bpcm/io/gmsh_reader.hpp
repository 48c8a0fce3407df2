#pragma once
/// \file
/// Reader for Gmsh `.msh` version 4.1 ASCII files: 3-node triangles (2D) or 4-node tetrahedra
/// (3D) with their physical groups as regions, and the lower-dimensional physical groups as
/// boundary node sets.
///
/// Choices (docs/meshing.md):
/// - cell_region is the physical tag of the cell's entity; 0 when the entity is in no physical
///   group; an entity in two or more D-dimensional physical groups is rejected (a cell has one
///   region).
/// - Cells with the wrong orientation (clockwise triangles, negative tetrahedra) are reordered,
///   since Gmsh orients triangles by the surface normal, which depends on how the user drew the
///   curve loop; degenerate cells (zero area/volume) are rejected naming the element tag.
/// - Only nodes used by a cell are kept, in file order; a boundary group that touches any
///   other node is rejected. 2D meshes must lie in the plane z = 0.
/// - Every error names the file and line: `bpcm: mesh.msh:17: expected $EndNodes, got ...`.

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <istream>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/gmsh_types.hpp"
#include "bpcm/io/line_reader.hpp"

namespace bpcm {

namespace detail {

/// The Gmsh flavour of the line reader: sections close with `$End<name>`.
class msh_lines : public line_reader {
 public:
  using line_reader::line_reader;

  /// Reads the closing line `$End<name>`.
  void expect_end(std::string_view name) {
    const std::string end = "$End" + std::string(name);
    next(end);
    if (tokens().size() != 1 || tokens()[0] != end) error("expected ", end, ", got '", text(), "'");
  }
};

/// Node count and name of the element types the reader understands.
struct msh_element_type {
  int nodes;
  int dim;
  const char* name;
};

inline const msh_element_type* msh_known_type(int type) {
  static constexpr msh_element_type line{2, 1, "2-node line"};
  static constexpr msh_element_type triangle{3, 2, "3-node triangle"};
  static constexpr msh_element_type tetrahedron{4, 3, "4-node tetrahedron"};
  static constexpr msh_element_type point{1, 0, "1-node point"};
  switch (type) {
    case 1:
      return &line;
    case 2:
      return &triangle;
    case 4:
      return &tetrahedron;
    case 15:
      return &point;
    default:
      return nullptr;
  }
}

inline const char* msh_unsupported_type_name(int type) {
  switch (type) {
    case 3:
      return "4-node quadrangle";
    case 5:
      return "8-node hexahedron";
    case 6:
      return "6-node prism";
    case 7:
      return "5-node pyramid";
    case 8:
      return "3-node second-order line";
    case 9:
      return "6-node second-order triangle";
    case 10:
      return "9-node second-order quadrangle";
    case 11:
      return "10-node second-order tetrahedron";
    default:
      return "element";
  }
}

/// Signed area ×2 (2D) or signed volume ×6 (3D) of a simplex, and its longest edge.
template <int D>
std::pair<double, double> msh_simplex_measure(const std::array<vec<D>, D + 1>& p) {
  double measure = 0.0;
  if constexpr (D == 2) {
    const vec<2> a = p[1] - p[0], b = p[2] - p[0];
    measure = a.x() * b.y() - a.y() * b.x();
  } else {
    measure = (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]);
  }
  double longest = 0.0;
  for (int i = 0; i <= D; ++i)
    for (int j = i + 1; j <= D; ++j) longest = std::max(longest, (p[i] - p[j]).norm());
  return {measure, longest};
}

/// A physical group being collected while the elements are read (nodes still as raw indices).
template <int D>
struct msh_group_builder {
  std::vector<index> raw_nodes;
  std::vector<int> node_lines;  ///< line of the element that brought each node (for errors)
  std::vector<std::array<index, D>> raw_facets;
};

}  // namespace detail

/// Reads a Gmsh 4.1 ASCII mesh of dimension D from `in`; `source` names the input in errors.
template <int D>
gmsh_mesh<D> read_gmsh(std::istream& in, const std::string& source = "<stream>") {
  static_assert(D == 2 || D == 3, "bpcm: read_gmsh<D> needs D = 2 or 3");
  detail::msh_lines lines(in, source);
  constexpr const char* cell_word = D == 2 ? "triangle" : "tetrahedron";
  constexpr const char* cell_words = D == 2 ? "triangles" : "tetrahedra";
  constexpr int cell_type = D == 2 ? 2 : 4;

  gmsh_mesh<D> out;
  bool seen_format = false, seen_names = false, seen_entities = false, seen_nodes = false,
       seen_elements = false;
  // Physical tags of each entity, keyed by (dimension, entity tag).
  std::map<std::pair<int, int>, std::vector<int>> entity_physicals;

  // Raw nodes in file order; tag → raw index.
  std::vector<Eigen::Vector3d> raw_xyz;
  std::vector<std::size_t> raw_tags;
  std::vector<int> raw_node_lines;
  std::unordered_map<std::size_t, index> raw_of_tag;

  std::vector<std::array<index, D + 1>> raw_cells;
  std::vector<int> cell_regions, cell_lines;
  std::map<std::pair<int, int>, detail::msh_group_builder<D>> groups;
  std::set<std::size_t> element_tags;

  auto read_format = [&] {
    const auto& t = lines.next(3, "version, file type and data size");
    if (t[0] != "4.1")
      lines.error("unsupported .msh version '", t[0],
                  "', expected 4.1 (save with gmsh -format msh41 or Mesh.MshFileVersion = 4.1)");
    if (t[1] == "1")
      lines.error(
          "binary .msh files are not supported, expected file type 0 (ASCII; save with "
          "Mesh.Binary = 0)");
    if (t[1] != "0") lines.error("expected file type 0 (ASCII), got '", t[1], "'");
    if (t[2] != "8") lines.error("expected data size 8, got '", t[2], "'");
    lines.expect_end("MeshFormat");
  };

  auto read_physical_names = [&] {
    const auto n = lines.integer<int>(lines.next(1, "the number of physical names")[0],
                                      "the number of physical names");
    if (n < 0) lines.error("negative number of physical names ", n);
    for (int i = 0; i < n; ++i) {
      const auto& t = lines.next("a physical name: dimension, tag and \"name\"");
      if (t.size() < 3)
        lines.error("expected dimension, tag and \"name\", got '", lines.text(), "'");
      gmsh_physical_name p;
      p.dim = lines.integer<int>(t[0], "a physical group dimension");
      p.tag = lines.integer<int>(t[1], "a physical tag");
      if (p.dim < 0 || p.dim > 3) lines.error("physical group dimension ", p.dim, " is not 0..3");
      const std::string& text = lines.text();
      const auto first = text.find('"'), last = text.rfind('"');
      if (first == std::string::npos || last == first)
        lines.error("expected a quoted physical name, got '", lines.text(), "'");
      p.name = text.substr(first + 1, last - first - 1);
      out.physical_names.push_back(std::move(p));
    }
    lines.expect_end("PhysicalNames");
  };

  auto read_entities = [&] {
    const auto& counts = lines.next(4, "numbers of points, curves, surfaces and volumes");
    std::array<long, 4> n{};
    for (int d = 0; d < 4; ++d) {
      n[d] = lines.integer<long>(counts[d], "an entity count");
      if (n[d] < 0) lines.error("negative entity count ", n[d]);
    }
    for (int d = 0; d < 4; ++d)
      for (long i = 0; i < n[d]; ++i) {
        // point: tag x y z nphys phys…; others: tag 6×bbox nphys phys… nbound bound…
        const auto& t = lines.next(d == 0 ? "a point entity" : "an entity");
        const std::size_t fixed = d == 0 ? 5 : 8;
        if (t.size() < fixed)
          lines.error("expected an entity of dimension ", d, " with at least ", fixed,
                      " fields, got '", lines.text(), "'");
        const int tag = lines.integer<int>(t[0], "an entity tag");
        for (std::size_t k = 1; k + 1 < fixed; ++k) lines.real(t[k], "an entity coordinate");
        const auto nphys = lines.integer<long>(t[fixed - 1], "the number of physical tags");
        if (nphys < 0 || t.size() < fixed + nphys)
          lines.error("entity ", tag, " declares ", nphys, " physical tags but the line has ",
                      t.size() - fixed, " more fields");
        std::vector<int> phys;
        for (long k = 0; k < nphys; ++k)
          phys.push_back(lines.integer<int>(t[fixed + k], "a physical tag"));
        std::size_t used = fixed + nphys;
        if (d > 0) {
          if (t.size() < used + 1)
            lines.error("entity ", tag, ": expected the number of bounding entities");
          const auto nbound = lines.integer<long>(t[used], "the number of bounding entities");
          if (nbound < 0) lines.error("negative number of bounding entities ", nbound);
          used += 1 + nbound;
          for (std::size_t k = fixed + nphys + 1; k < std::min(used, t.size()); ++k)
            lines.integer<int>(t[k], "a bounding entity tag");
        }
        if (t.size() != used)
          lines.error("entity ", tag, " of dimension ", d, ": expected ", used, " fields, got ",
                      t.size());
        if (!entity_physicals.emplace(std::pair{d, tag}, std::move(phys)).second)
          lines.error("duplicate entity tag ", tag, " of dimension ", d);
      }
    lines.expect_end("Entities");
  };

  auto read_nodes = [&] {
    const auto& h = lines.next(4, "numEntityBlocks numNodes minNodeTag maxNodeTag");
    const auto blocks = lines.integer<long>(h[0], "the number of node blocks");
    const auto total = lines.integer<long>(h[1], "the number of nodes");
    const auto min_tag = lines.integer<std::size_t>(h[2], "the minimum node tag");
    const auto max_tag = lines.integer<std::size_t>(h[3], "the maximum node tag");
    if (blocks < 0 || total < 0) lines.error("negative node block or node count");
    const int header_line = lines.line();
    long read = 0;
    for (long b = 0; b < blocks; ++b) {
      const auto& bh = lines.next(4, "a node block: entityDim entityTag parametric numNodes");
      const int edim = lines.integer<int>(bh[0], "an entity dimension");
      lines.integer<int>(bh[1], "an entity tag");
      const int parametric = lines.integer<int>(bh[2], "the parametric flag");
      const auto count = lines.integer<long>(bh[3], "the number of nodes in the block");
      if (edim < 0 || edim > 3) lines.error("entity dimension ", edim, " is not 0..3");
      if (parametric != 0 && parametric != 1)
        lines.error("expected parametric flag 0 or 1, got ", parametric);
      if (count < 0) lines.error("negative number of nodes in the block ", count);
      if (read + count > total)
        lines.error("node blocks hold more nodes than the ", total, " declared at line ",
                    header_line);
      const std::size_t first = raw_tags.size();
      for (long k = 0; k < count; ++k) {
        const auto tag = lines.integer<std::size_t>(lines.next(1, "a node tag")[0], "a node tag");
        if (tag < min_tag || tag > max_tag)
          lines.error("node tag ", tag, " outside the range [", min_tag, ", ", max_tag,
                      "] declared at line ", header_line);
        const auto [it, inserted] = raw_of_tag.emplace(tag, static_cast<index>(raw_tags.size()));
        if (!inserted)
          lines.error("duplicate node tag ", tag, " (first at line ", raw_node_lines[it->second],
                      ")");
        raw_tags.push_back(tag);
        raw_node_lines.push_back(lines.line());
      }
      const std::size_t fields = 3 + (parametric ? static_cast<std::size_t>(edim) : 0);
      for (long k = 0; k < count; ++k) {
        const auto& c = lines.next(fields, "node coordinates");
        raw_xyz.emplace_back(lines.real(c[0], "x"), lines.real(c[1], "y"), lines.real(c[2], "z"));
        for (std::size_t u = 3; u < fields; ++u) lines.real(c[u], "a parametric coordinate");
        // Errors about a node point at its coordinate line from here on.
        raw_node_lines[first + k] = lines.line();
      }
      read += count;
    }
    if (read != total)
      lines.error_at(header_line, "this line declares ", total, " nodes but the ", blocks,
                     " node blocks hold ", read);
    lines.expect_end("Nodes");
  };

  auto read_elements = [&] {
    const auto& h = lines.next(4, "numEntityBlocks numElements minElementTag maxElementTag");
    const auto blocks = lines.integer<long>(h[0], "the number of element blocks");
    const auto total = lines.integer<long>(h[1], "the number of elements");
    const auto min_tag = lines.integer<std::size_t>(h[2], "the minimum element tag");
    const auto max_tag = lines.integer<std::size_t>(h[3], "the maximum element tag");
    if (blocks < 0 || total < 0) lines.error("negative element block or element count");
    const int header_line = lines.line();
    long read = 0;
    for (long b = 0; b < blocks; ++b) {
      const auto& bh = lines.next(4, "an element block: entityDim entityTag elementType count");
      const int edim = lines.integer<int>(bh[0], "an entity dimension");
      const int etag = lines.integer<int>(bh[1], "an entity tag");
      const int type = lines.integer<int>(bh[2], "an element type");
      const auto count = lines.integer<long>(bh[3], "the number of elements in the block");
      if (count < 0) lines.error("negative number of elements in the block ", count);
      if (read + count > total)
        lines.error("element blocks hold more elements than the ", total, " declared at line ",
                    header_line);
      const auto* known = detail::msh_known_type(type);
      if (!known)
        lines.error("element type ", type, " (", detail::msh_unsupported_type_name(type),
                    ") is not supported; bpcm reads ", cell_words, " (type ", cell_type,
                    ") and, for boundary groups, lower-dimensional simplices");
      if (known->dim > D)
        lines.error("a ", D, "D mesh cannot hold ", known->name, " elements (type ", type,
                    "); read the file with read_gmsh<3>");
      // Point elements may carry a node set on an entity of any lower dimension (write_gmsh
      // stores node-only boundary groups that way); other elements live on their own dimension.
      if (type == 15 ? (edim < 0 || edim >= D) : known->dim != edim)
        lines.error(known->name, " elements on an entity of dimension ", edim);
      if (!seen_entities) lines.error("$Elements before $Entities (needed for physical groups)");
      const auto entity = entity_physicals.find({edim, etag});
      if (entity == entity_physicals.end())
        lines.error("element block on entity ", etag, " of dimension ", edim,
                    ", which $Entities does not declare");
      const std::vector<int>& phys = entity->second;
      const bool is_cell = known->dim == D;
      int region = 0;
      if (is_cell && phys.size() > 1)
        lines.error("entity ", etag, " of dimension ", D, " is in ", phys.size(),
                    " physical groups (tags ", phys[0], ", ", phys[1],
                    ", ...); a cell needs exactly one region");
      if (is_cell && phys.size() == 1) region = phys[0];

      for (long k = 0; k < count; ++k) {
        const auto& t =
            lines.next(static_cast<std::size_t>(known->nodes) + 1,
                       is_cell ? "an element tag and its node tags" : "an element and its nodes");
        const auto tag = lines.integer<std::size_t>(t[0], "an element tag");
        if (tag < min_tag || tag > max_tag)
          lines.error("element tag ", tag, " outside the range [", min_tag, ", ", max_tag,
                      "] declared at line ", header_line);
        if (!element_tags.insert(tag).second) lines.error("duplicate element tag ", tag);
        std::array<index, 4> raw{};
        for (int n = 0; n < known->nodes; ++n) {
          const auto node_tag = lines.integer<std::size_t>(t[n + 1], "a node tag");
          const auto it = raw_of_tag.find(node_tag);
          if (it == raw_of_tag.end())
            lines.error("element ", tag, " refers to node ", node_tag,
                        ", which $Nodes does not hold");
          raw[n] = it->second;
        }
        if (is_cell) {
          std::array<index, D + 1> cell{};
          std::copy_n(raw.begin(), D + 1, cell.begin());
          raw_cells.push_back(cell);
          cell_regions.push_back(region);
          cell_lines.push_back(lines.line());
          out.cell_tags.push_back(tag);
          continue;
        }
        for (int p : phys) {
          auto& g = groups[{edim, p}];
          for (int n = 0; n < known->nodes; ++n) {
            g.raw_nodes.push_back(raw[n]);
            g.node_lines.push_back(lines.line());
          }
          if (known->dim == D - 1 && edim == D - 1) {
            std::array<index, D> f{};
            std::copy_n(raw.begin(), D, f.begin());
            g.raw_facets.push_back(f);
          }
        }
      }
      read += count;
    }
    if (read != total)
      lines.error_at(header_line, "this line declares ", total, " elements but the ", blocks,
                     " element blocks hold ", read);
    lines.expect_end("Elements");
  };

  while (lines.advance()) {
    const auto& t = lines.tokens();
    const std::string_view head = t[0];
    if (t.size() != 1 || head.empty() || head[0] != '$')
      lines.error("expected a section header such as $Nodes, got '", lines.text(), "'");
    if (!seen_format && head != "$MeshFormat")
      lines.error("expected $MeshFormat as the first section, got '", head, "'");
    auto once = [&](bool& seen) {
      if (seen) lines.error("duplicate ", head, " section");
      seen = true;
    };
    if (head == "$MeshFormat") {
      once(seen_format);
      read_format();
    } else if (head == "$PhysicalNames") {
      once(seen_names);
      read_physical_names();
    } else if (head == "$Entities") {
      once(seen_entities);
      read_entities();
    } else if (head == "$PartitionedEntities") {
      lines.error("partitioned meshes are not supported; save the mesh unpartitioned");
    } else if (head == "$Nodes") {
      once(seen_nodes);
      if (!seen_entities) lines.error("$Nodes before $Entities");
      read_nodes();
    } else if (head == "$Elements") {
      once(seen_elements);
      if (!seen_nodes) lines.error("$Elements before $Nodes");
      read_elements();
    } else {
      // Sections the mesh does not need ($Periodic, $NodeData, …) are skipped, as the format
      // asks readers to do with sections they do not know.
      const std::string end = "$End" + std::string(head.substr(1));
      const int start = lines.line();
      do {
        if (!lines.advance())
          lines.error("unexpected end of file, expected ", end, " (section opened at line ", start,
                      ")");
      } while (!(lines.tokens().size() == 1 && lines.tokens()[0] == end));
    }
  }
  if (!seen_format) lines.error("empty file, expected $MeshFormat");
  if (!seen_nodes) lines.error("end of file without a $Nodes section");
  if (!seen_elements) lines.error("end of file without an $Elements section");
  if (raw_cells.empty())
    lines.error("the file holds no ", cell_words, " (element type ", cell_type, ")",
                D == 3 ? "; a 2D mesh is read with read_gmsh<2>" : "");

  // Keep the nodes used by cells, in file order.
  std::vector<index> new_of_raw(raw_tags.size(), no_index);
  for (const auto& c : raw_cells)
    for (index r : c) new_of_raw[r] = 0;
  index next = 0;
  for (std::size_t r = 0; r < raw_tags.size(); ++r) {
    if (new_of_raw[r] == no_index) continue;
    new_of_raw[r] = next++;
    const Eigen::Vector3d& x = raw_xyz[r];
    if constexpr (D == 2) {
      // Gmsh writes planar 2D geometry with z exactly 0; anything else is a surface in space.
      const double scale = 1.0 + std::max(std::abs(x.x()), std::abs(x.y()));
      if (std::abs(x.z()) > 1e-12 * scale)
        lines.error_at(raw_node_lines[r], "node ", raw_tags[r], " has z = ", x.z(),
                       "; a 2D mesh must lie in the plane z = 0");
      out.mesh.nodes.emplace_back(x.x(), x.y());
    } else {
      out.mesh.nodes.push_back(x);
    }
    out.node_tags.push_back(raw_tags[r]);
  }

  out.mesh.cells.reserve(raw_cells.size());
  for (std::size_t c = 0; c < raw_cells.size(); ++c) {
    std::array<index, D + 1> cell{};
    std::array<vec<D>, D + 1> p;
    for (int k = 0; k <= D; ++k) {
      cell[k] = new_of_raw[raw_cells[c][k]];
      p[k] = out.mesh.nodes[cell[k]];
    }
    const auto [measure, longest] = detail::msh_simplex_measure<D>(p);
    // Relative test: a cell whose area (volume) is round-off next to its longest edge squared
    // (cubed) has no usable B matrix.
    if (!(std::abs(measure) > 1e-12 * std::pow(longest, D)))
      lines.error_at(cell_lines[c], cell_word, " element ", out.cell_tags[c], " is degenerate (",
                     D == 2 ? "signed area " : "signed volume ", measure / (D == 2 ? 2.0 : 6.0),
                     ")");
    if (measure < 0.0) {
      std::swap(cell[1], cell[2]);
      ++out.reoriented;
    }
    out.mesh.cells.push_back(cell);
  }
  out.mesh.cell_region = std::move(cell_regions);

  for (auto& [key, builder] : groups) {
    gmsh_group<D> g;
    g.dim = key.first;
    g.tag = key.second;
    for (const auto& p : out.physical_names)
      if (p.dim == g.dim && p.tag == g.tag) g.name = p.name;
    for (std::size_t k = 0; k < builder.raw_nodes.size(); ++k) {
      const index n = new_of_raw[builder.raw_nodes[k]];
      if (n == no_index)
        lines.error_at(builder.node_lines[k], "physical group ", g.tag, g.name.empty() ? "" : " '",
                       g.name, g.name.empty() ? "" : "'", " uses node ",
                       raw_tags[builder.raw_nodes[k]], ", which no ", cell_word, " uses");
      g.nodes.push_back(n);
    }
    std::sort(g.nodes.begin(), g.nodes.end());
    g.nodes.erase(std::unique(g.nodes.begin(), g.nodes.end()), g.nodes.end());
    for (const auto& f : builder.raw_facets) {
      std::array<index, D> nf{};
      for (int k = 0; k < D; ++k) nf[k] = new_of_raw[f[k]];
      g.facets.push_back(nf);
    }
    out.groups.push_back(std::move(g));
  }
  return out;
}

/// Reads a Gmsh 4.1 ASCII mesh of dimension D from the file at `path`.
template <int D>
gmsh_mesh<D> read_gmsh(const std::string& path) {
  std::ifstream in(path);
  require(in.good(), "cannot open Gmsh file '", path, "'");
  return read_gmsh<D>(in, path);
}

}  // namespace bpcm
