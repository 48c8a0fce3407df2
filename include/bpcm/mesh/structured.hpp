#pragma once
/// \file
/// Structured simplex meshes of a rectangle (tri3) and a box (tet4), for tests, benchmarks and
/// the laboratory-scale examples. Cells are positively oriented (counter-clockwise triangles,
/// tetrahedra with positive signed volume).

#include <array>

#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"

namespace bpcm {

/// Rectangle [lo, hi] split into nx × ny quads, each cut into two triangles. The diagonal
/// alternates in a checkerboard so that the mesh has no preferred shear direction (a single
/// diagonal direction biases where a shear band forms).
inline simplex_mesh<2> structured_rectangle(const vec<2>& lo, const vec<2>& hi, int nx, int ny) {
  require(nx > 0 && ny > 0, "structured_rectangle needs nx, ny > 0, got ", nx, " x ", ny);
  require((hi.array() > lo.array()).all(), "structured_rectangle: hi must exceed lo, got lo (",
          lo.transpose(), ") hi (", hi.transpose(), ")");
  simplex_mesh<2> m;
  m.nodes.reserve(static_cast<std::size_t>(nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.nodes.emplace_back(lo.x() + (hi.x() - lo.x()) * i / nx,
                           lo.y() + (hi.y() - lo.y()) * j / ny);
  auto id = [nx](int i, int j) { return static_cast<index>(j * (nx + 1) + i); };
  m.cells.reserve(static_cast<std::size_t>(2) * nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const index a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        m.cells.push_back({a, b, c});
        m.cells.push_back({a, c, d});
      } else {
        m.cells.push_back({a, b, d});
        m.cells.push_back({b, c, d});
      }
    }
  return m;
}

/// Box [lo, hi] split into nx × ny × nz hexahedra, each cut into six tetrahedra around its main
/// diagonal (Kuhn triangulation, conforming across neighbouring hexahedra).
inline simplex_mesh<3> structured_box(const vec<3>& lo, const vec<3>& hi, int nx, int ny, int nz) {
  require(nx > 0 && ny > 0 && nz > 0, "structured_box needs nx, ny, nz > 0, got ", nx, " x ", ny,
          " x ", nz);
  require((hi.array() > lo.array()).all(), "structured_box: hi must exceed lo, got lo (",
          lo.transpose(), ") hi (", hi.transpose(), ")");
  simplex_mesh<3> m;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        m.nodes.emplace_back(lo.x() + (hi.x() - lo.x()) * i / nx,
                             lo.y() + (hi.y() - lo.y()) * j / ny,
                             lo.z() + (hi.z() - lo.z()) * k / nz);
  auto id = [nx, ny](int i, int j, int k) {
    return static_cast<index>((k * (ny + 1) + j) * (nx + 1) + i);
  };
  // The six paths from corner 0 to corner 7 of the unit cube, one tetrahedron each.
  static constexpr std::array<std::array<int, 3>, 6> axis_orders{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& order : axis_orders) {
          std::array<int, 3> step{0, 0, 0};
          std::array<index, 4> cell{id(i, j, k), 0, 0, 0};
          for (int s = 0; s < 3; ++s) {
            step[order[s]] = 1;
            cell[s + 1] = id(i + step[0], j + step[1], k + step[2]);
          }
          const vec<3>& p0 = m.nodes[cell[0]];
          const double v6 =
              (m.nodes[cell[1]] - p0).cross(m.nodes[cell[2]] - p0).dot(m.nodes[cell[3]] - p0);
          if (v6 < 0.0) std::swap(cell[2], cell[3]);
          m.cells.push_back(cell);
        }
  return m;
}

}  // namespace bpcm
