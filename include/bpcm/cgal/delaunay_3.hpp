#pragma once
/// \file
/// Tetrahedral meshes in 3D from CGAL's Delaunay triangulation (`Delaunay_triangulation_3`):
/// the Delaunay tetrahedra of a point set (a mesh of its convex hull), and a mesh of a convex
/// polyhedron from points spread over its boundary and inside it.
///
/// Why not CGAL Mesh_3 (`make_mesh_3` on a polyhedral domain): one translation unit using it
/// took 85 s and 3.6 GB of compiler memory on the project's 2-core CI machine (Release, CGAL
/// 5.5), too heavy for a test suite that also builds under sanitizers. Boxes have the
/// structured path (`structured_box` in mesh/structured.hpp); convex blocks use this header;
/// general shapes come from Gmsh files (io/gmsh.hpp). See docs/meshing.md.

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include "bpcm/cgal/requires_cgal.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm::cgal {

namespace detail {

using kernel_3 = CGAL::Exact_predicates_inexact_constructions_kernel;
using vertex_3 = CGAL::Triangulation_vertex_base_with_info_3<index, kernel_3>;
using tds_3 = CGAL::Triangulation_data_structure_3<vertex_3>;
using delaunay_3 = CGAL::Delaunay_triangulation_3<kernel_3, tds_3>;

inline double signed_volume6(const std::vector<vec<3>>& x, const std::array<index, 4>& c) {
  return (x[c[1]] - x[c[0]]).cross(x[c[2]] - x[c[0]]).dot(x[c[3]] - x[c[0]]);
}

inline double longest_edge(const std::vector<vec<3>>& x, const std::array<index, 4>& c) {
  double l = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) l = std::max(l, (x[c[i]] - x[c[j]]).norm());
  return l;
}

/// Triangulates `points` (node i = points[i]); fails on duplicates or a flat point set.
inline delaunay_3 triangulate(const std::vector<vec<3>>& points, const char* who) {
  require(points.size() >= 4, who, ": needs at least 4 points, got ", points.size());
  std::vector<std::pair<kernel_3::Point_3, index>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const vec<3>& p = points[i];
    require(p.allFinite(), who, ": point ", i, " is not finite (", p.transpose(), ")");
    input.emplace_back(kernel_3::Point_3(p.x(), p.y(), p.z()), static_cast<index>(i));
  }
  // The range insertion sorts the points along a space-filling curve first: fast, and the
  // result depends only on the input.
  delaunay_3 dt(input.begin(), input.end());
  require(dt.dimension() == 3, who, ": the points span only ", dt.dimension(),
          " dimension(s); tetrahedra need points that are not coplanar");
  if (dt.number_of_vertices() != points.size()) {
    std::map<std::array<double, 3>, std::size_t> first;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto [it, fresh] =
          first.emplace(std::array<double, 3>{points[i].x(), points[i].y(), points[i].z()}, i);
      if (!fresh)
        fail(who, ": points ", it->second, " and ", i, " coincide at (", points[i].transpose(),
             ")");
    }
  }
  return dt;
}

/// The finite cells of `dt` as positively oriented tetrahedra over `points`.
inline simplex_mesh<3> to_mesh(const delaunay_3& dt, const std::vector<vec<3>>& points) {
  simplex_mesh<3> m;
  m.nodes = points;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    std::array<index, 4> cell{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                              c->vertex(3)->info()};
    if (signed_volume6(points, cell) < 0.0) std::swap(cell[2], cell[3]);
    m.cells.push_back(cell);
  }
  return m;
}

}  // namespace detail

/// Delaunay tetrahedra of `points`: a mesh of their convex hull whose node i is points[i].
/// Suited to convex point sets (every point is a node; points inside the hull are kept).
inline simplex_mesh<3> delaunay_tetrahedra(const std::vector<vec<3>>& points) {
  const auto dt = detail::triangulate(points, "delaunay_tetrahedra");
  return detail::to_mesh(dt, points);
}

/// Tetrahedra filling the convex hull of `vertices`, with edges of about `spacing`: the hull
/// edges and faces are sampled at that spacing, a cubic lattice of the same spacing fills the
/// inside (kept half a spacing away from the faces), and the Delaunay tetrahedra of all the
/// points make the mesh. Every cell gets `region`.
///
/// Points interpolated on a slanted face can round to just outside its plane; the Delaunay
/// hull then carries flat tetrahedra over such faces. Those are peeled off (they have a free
/// facet and no volume next to their size), which leaves the boundary closed.
inline simplex_mesh<3> mesh_convex_polyhedron(const std::vector<vec<3>>& vertices, double spacing,
                                              int region = 0) {
  const char* who = "mesh_convex_polyhedron";
  require(std::isfinite(spacing) && spacing > 0.0, who, ": spacing must be > 0, got ", spacing);
  const auto hull = detail::triangulate(vertices, who);

  // Hull triangles (outward orientation) from the cells that touch the infinite vertex.
  std::vector<std::array<index, 3>> faces;
  for (auto c = hull.all_cells_begin(); c != hull.all_cells_end(); ++c) {
    if (!hull.is_infinite(c)) continue;
    const int inf = c->index(hull.infinite_vertex());
    std::array<index, 3> f{};
    for (int k = 0, n = 0; k < 4; ++k)
      if (k != inf) f[n++] = c->vertex(k)->info();
    faces.push_back(f);
  }
  std::sort(faces.begin(), faces.end());  // deterministic order, whatever the cell storage
  const vec<3> centre = [&] {
    vec<3> s = vec<3>::Zero();
    for (const auto& v : vertices) s += v;
    return vec<3>(s / static_cast<double>(vertices.size()));
  }();

  std::vector<vec<3>> points;
  // Only the hull's own corners: interior input points would be mesh nodes of their own.
  std::vector<index> corner(vertices.size(), no_index);
  for (const auto& f : faces)
    for (index v : f)
      if (corner[v] == no_index) {
        corner[v] = static_cast<index>(points.size());
        points.push_back(vertices[v]);
      }
  // Edge points, each edge sampled once from its lower-numbered end so neighbours agree.
  std::map<std::pair<index, index>, bool> edges;
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) edges.emplace(std::minmax(f[k], f[(k + 1) % 3]), true);
  for (const auto& [e, unused] : edges) {
    const vec<3>& a = vertices[e.first];
    const vec<3>& b = vertices[e.second];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int i = 1; i < n; ++i) points.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  // Face points strictly inside each hull triangle, on a barycentric lattice; and the face
  // planes (outward normal, offset) for the inside test of the lattice below.
  std::vector<std::pair<vec<3>, double>> planes;
  for (const auto& f : faces) {
    const vec<3>& a = vertices[f[0]];
    const vec<3>& b = vertices[f[1]];
    const vec<3>& c = vertices[f[2]];
    vec<3> normal = (b - a).cross(c - a).normalized();
    if (normal.dot(centre - a) > 0.0) normal = -normal;
    planes.emplace_back(normal, normal.dot(a));
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 1; i < n; ++i)
      for (int j = 1; i + j < n; ++j)
        points.push_back(a + (b - a) * (static_cast<double>(i) / n) +
                         (c - a) * (static_cast<double>(j) / n));
  }
  // Inside: a cubic lattice, half a spacing clear of every face.
  vec<3> lo = vertices[0], hi = vertices[0];
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3i count = ((hi - lo) / spacing).array().ceil().cast<int>().max(1).matrix();
  const vec<3> step = (hi - lo).cwiseQuotient(count.cast<double>());
  for (int k = 1; k < count.z(); ++k)
    for (int j = 1; j < count.y(); ++j)
      for (int i = 1; i < count.x(); ++i) {
        const vec<3> p = lo + step.cwiseProduct(vec<3>(i, j, k));
        bool clear = true;
        for (const auto& [normal, offset] : planes)
          if (normal.dot(p) - offset > -0.5 * spacing) {
            clear = false;
            break;
          }
        if (clear) points.push_back(p);
      }

  auto mesh = detail::to_mesh(detail::triangulate(points, who), points);

  // Peel flat tetrahedra off the boundary, outside in.
  std::vector<char> alive(mesh.cells.size(), 1);
  auto flat = [&](index c) {
    const auto& cell = mesh.cells[c];
    return std::abs(detail::signed_volume6(mesh.nodes, cell)) <=
           1e-9 * std::pow(detail::longest_edge(mesh.nodes, cell), 3);
  };
  for (bool peeled = true; peeled;) {
    peeled = false;
    for (const auto& f : free_facets<3>(mesh.nodes, mesh.cells, &alive))
      if (alive[f.cell] && flat(f.cell)) {
        alive[f.cell] = 0;
        peeled = true;
      }
  }
  std::vector<std::array<index, 4>> kept;
  for (index c = 0; c < static_cast<index>(mesh.cells.size()); ++c)
    if (alive[c]) {
      require(!flat(c), who, ": a flat tetrahedron remains inside the mesh (cell ", c, ")");
      kept.push_back(mesh.cells[c]);
    }
  // Keep the nodes that cells use (a peeled cell may have been the only user of a node).
  std::vector<index> renumber(mesh.nodes.size(), no_index);
  for (const auto& cell : kept)
    for (index n : cell) renumber[n] = 0;
  simplex_mesh<3> out;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    if (renumber[n] == 0) {
      renumber[n] = static_cast<index>(out.nodes.size());
      out.nodes.push_back(mesh.nodes[n]);
    }
  for (auto& cell : kept)
    for (index& n : cell) n = renumber[n];
  out.cells = std::move(kept);
  out.cell_region.assign(out.cells.size(), region);
  return out;
}

}  // namespace bpcm::cgal
