#pragma once
/// \file
/// What a Gmsh `.msh` file holds beyond the bare simplex mesh: the physical names, the boundary
/// groups (physical groups of lower dimension, used for boundary conditions) and the original
/// node and element tags. Shared by the reader (io/gmsh_reader.hpp) and the writer
/// (io/gmsh_writer.hpp).

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

/// One entry of `$PhysicalNames`: the dimension of the group, its tag and its name.
struct gmsh_physical_name {
  int dim = 0;
  int tag = 0;
  std::string name;
};

/// A physical group of dimension below D (points, lines, and in 3D surfaces): the boundary sets
/// that users tag in Gmsh for supports and loads.
template <int D>
struct gmsh_group {
  int dim = 0;       ///< dimension of the physical group (0 … D−1)
  int tag = 0;       ///< physical tag
  std::string name;  ///< from $PhysicalNames, empty when the group is unnamed
  /// Mesh nodes touched by the group's elements, sorted and unique.
  std::vector<index> nodes;
  /// The group's edges (2D) or triangles (3D) when dim == D−1, node order as in the file.
  std::vector<std::array<index, D>> facets;
};

/// A mesh read from a Gmsh file. Regions of `mesh.cell_region` are the physical tags of the
/// D-dimensional physical groups (0 for cells in an entity without a physical group).
template <int D>
struct gmsh_mesh {
  simplex_mesh<D> mesh;
  std::vector<std::size_t> node_tags;  ///< Gmsh tag of each mesh node
  std::vector<std::size_t> cell_tags;  ///< Gmsh element tag of each cell
  std::vector<gmsh_physical_name> physical_names;
  std::vector<gmsh_group<D>> groups;  ///< physical groups of dimension < D, by (dim, tag)
  /// Number of cells whose node order was reversed to make them positively oriented.
  index reoriented = 0;

  /// Region (physical tag) of the D-dimensional physical group called `name`.
  int region(std::string_view name) const {
    for (const auto& p : physical_names)
      if (p.dim == D && p.name == name) return p.tag;
    fail("gmsh mesh has no ", D, "-dimensional physical group named '", name, "'");
  }

  /// Name of region `region`, empty when the physical group has no name.
  std::string region_name(int region) const {
    for (const auto& p : physical_names)
      if (p.dim == D && p.tag == region) return p.name;
    return {};
  }

  /// The boundary group called `name` (any dimension below D).
  const gmsh_group<D>& group(std::string_view name) const {
    for (const auto& g : groups)
      if (g.name == name) return g;
    fail("gmsh mesh has no boundary group named '", name, "'");
  }
};

}  // namespace bpcm
