#pragma once
/// \file
/// Regions to fill with particles: a box (2D or 3D), a 2D polygon with holes, a 3D closed
/// triangle surface, and the union of chosen cells of a simplex mesh (2D or 3D). Each answers its
/// bounds, its measure (area or volume) and the signed distance of a point to its boundary
/// (negative inside) with the direction that leads inward.

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "bpcm/core/aabb.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/geometry/distance.hpp"

namespace bpcm {

/// Signed distance to a region boundary and the unit direction in which it decreases fastest
/// (the outward normal of the closest boundary point).
template <int D>
struct boundary_distance {
  double distance;
  vec<D> outward;
};

template <int D>
struct box_region {
  vec<D> lo, hi;
  aabb<D> bounds() const { return {lo, hi}; }
  double measure() const { return (hi - lo).prod(); }
  boundary_distance<D> distance(const vec<D>& p) const {
    // Inside: the nearest wall. Outside: the excess over the farthest-violated wall (an upper
    // bound of the true distance near corners, which is all the packer needs).
    double best = -std::numeric_limits<double>::infinity();
    vec<D> n = vec<D>::Zero();
    for (int k = 0; k < D; ++k) {
      if (lo[k] - p[k] > best) best = lo[k] - p[k], n = -vec<D>::Unit(k);
      if (p[k] - hi[k] > best) best = p[k] - hi[k], n = vec<D>::Unit(k);
    }
    return {best, n};
  }
};

/// A simple polygon (counter-clockwise or clockwise) with optional holes.
struct polygon_region {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;

  aabb<2> bounds() const {
    aabb<2> b;
    for (const auto& p : outer) b.expand(p);
    return b;
  }
  static double signed_area(const std::vector<Eigen::Vector2d>& ring) {
    double a = 0.0;
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      const auto& p = ring[i];
      const auto& q = ring[(i + 1) % n];
      a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * a;
  }
  double measure() const {
    require(outer.size() >= 3, "polygon region needs at least 3 vertices, got ", outer.size());
    double a = std::abs(signed_area(outer));
    for (const auto& h : holes) a -= std::abs(signed_area(h));
    return a;
  }
  static bool inside_ring(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p) {
    bool in = false;  // crossing number along +x
    for (std::size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++) {
      const auto& a = ring[i];
      const auto& b = ring[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) &&
          p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
        in = !in;
    }
    return in;
  }
  bool contains(const Eigen::Vector2d& p) const {
    if (!inside_ring(outer, p)) return false;
    for (const auto& h : holes)
      if (inside_ring(h, p)) return false;
    return true;
  }
  boundary_distance<2> distance(const Eigen::Vector2d& p) const {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector2d closest = p;
    auto scan = [&](const std::vector<Eigen::Vector2d>& ring) {
      for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
        const Eigen::Vector2d c = closest_on_segment<2>(p, ring[i], ring[(i + 1) % n]);
        const double d = (p - c).squaredNorm();
        if (d < best) best = d, closest = c;
      }
    };
    scan(outer);
    for (const auto& h : holes) scan(h);
    const bool in = contains(p);
    const double d = std::sqrt(best);
    Eigen::Vector2d dir = d > 0.0 ? Eigen::Vector2d((p - closest) / d) : Eigen::Vector2d::Zero();
    if (in) dir = -dir;  // from inside, outward points from p towards the boundary
    return {in ? -d : d, dir};
  }
};

/// A closed, consistently oriented triangle surface (3D). Inside is decided by the parity of
/// crossings along a ray; distances scan every triangle (O(triangles)), which suits the
/// surfaces of a slope or a sample, not a million-triangle scan.
struct surface_region {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<index, 3>> triangles;

  aabb<3> bounds() const {
    aabb<3> b;
    for (const auto& p : vertices) b.expand(p);
    return b;
  }
  double measure() const {
    require(!triangles.empty(), "surface region has no triangles");
    double v6 = 0.0;  // divergence theorem: Σ a·(b×c) = 6V
    for (const auto& t : triangles) v6 += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
    return std::abs(v6) / 6.0;
  }
  bool contains(const Eigen::Vector3d& p) const {
    // Ray along a fixed, irrational direction so that it almost never grazes an edge.
    const Eigen::Vector3d dir = Eigen::Vector3d(1.0, 0.5772156649, 0.3183098862).normalized();
    int crossings = 0;
    for (const auto& t : triangles) {
      const Eigen::Vector3d a = vertices[t[0]], e1 = vertices[t[1]] - a, e2 = vertices[t[2]] - a;
      const Eigen::Vector3d h = dir.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-300) continue;
      const Eigen::Vector3d s = p - a;
      const double u = s.dot(h) / det;
      if (u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d q = s.cross(e1);
      const double v = dir.dot(q) / det;
      if (v < 0.0 || u + v > 1.0) continue;
      if (e2.dot(q) / det > 0.0) ++crossings;
    }
    return crossings % 2 == 1;
  }
  boundary_distance<3> distance(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d closest = p;
    for (const auto& t : triangles) {
      const Eigen::Vector3d c =
          closest_on_triangle(p, vertices[t[0]], vertices[t[1]], vertices[t[2]]);
      const double d = (p - c).squaredNorm();
      if (d < best) best = d, closest = c;
    }
    const bool in = contains(p);
    const double d = std::sqrt(best);
    Eigen::Vector3d dir = d > 0.0 ? Eigen::Vector3d((p - closest) / d) : Eigen::Vector3d::Zero();
    if (in) dir = -dir;
    return {in ? -d : d, dir};
  }
};

/// The union of the cells of one region of a simplex mesh (tri3 in 2D, tet4 in 3D), such as a
/// soil region drawn as a physical group in Gmsh (docs/examples/gmsh_slope.md). Its boundary is
/// the cells' free facets (free_facets, core/mesh.hpp): edges in 2D, a closed triangle surface
/// in 3D. Inside is decided by the parity of boundary crossings; distances scan every boundary
/// facet (O(facets), as surface_region), so the region suits a mesh drawn to outline a region,
/// not a fine one.
template <int D>
struct simplex_region {
  std::vector<vec<D>> vertices;
  std::vector<std::array<index, D>> facets;  ///< boundary edges (2D) or triangles (3D)
  double volume = 0.0;                       ///< area (2D) or volume (3D) of the cells

  /// The cells of `mesh` whose region is `region`; fails when there are none.
  static simplex_region of(const simplex_mesh<D>& mesh, int region) {
    std::vector<std::array<index, D + 1>> cells;
    simplex_region r;
    r.vertices = mesh.nodes;
    for (index c = 0; c < static_cast<index>(mesh.cells.size()); ++c) {
      if (mesh.region(c) != region) continue;
      cells.push_back(mesh.cells[c]);
      const auto& n = mesh.cells[c];
      if constexpr (D == 2) {
        const vec<2> a = mesh.nodes[n[1]] - mesh.nodes[n[0]],
                     b = mesh.nodes[n[2]] - mesh.nodes[n[0]];
        r.volume += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
      } else {
        r.volume += std::abs((mesh.nodes[n[1]] - mesh.nodes[n[0]])
                                 .cross(mesh.nodes[n[2]] - mesh.nodes[n[0]])
                                 .dot(mesh.nodes[n[3]] - mesh.nodes[n[0]])) /
                    6.0;
      }
    }
    require(!cells.empty(), "simplex region: the mesh has no cell in region ", region);
    for (const auto& f : free_facets<D>(mesh.nodes, cells)) r.facets.push_back(f.nodes);
    return r;
  }

  aabb<D> bounds() const {
    aabb<D> b;
    for (const auto& f : facets)
      for (index n : f) b.expand(vertices[n]);
    return b;
  }
  double measure() const { return volume; }
  bool contains(const vec<D>& p) const {
    bool in = false;
    if constexpr (D == 2) {
      // Crossing number along +x, edge by edge (the edges need not be chained into rings).
      for (const auto& f : facets) {
        const vec<2>& a = vertices[f[0]];
        const vec<2>& b = vertices[f[1]];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
          in = !in;
      }
    } else {
      // As surface_region: a ray along a fixed, irrational direction.
      const vec<3> dir = vec<3>(1.0, 0.5772156649, 0.3183098862).normalized();
      for (const auto& t : facets) {
        const vec<3> a = vertices[t[0]], e1 = vertices[t[1]] - a, e2 = vertices[t[2]] - a;
        const vec<3> h = dir.cross(e2);
        const double det = e1.dot(h);
        if (std::abs(det) < 1e-300) continue;
        const vec<3> s = p - a;
        const double u = s.dot(h) / det;
        if (u < 0.0 || u > 1.0) continue;
        const vec<3> q = s.cross(e1);
        const double v = dir.dot(q) / det;
        if (v < 0.0 || u + v > 1.0) continue;
        if (e2.dot(q) / det > 0.0) in = !in;
      }
    }
    return in;
  }
  boundary_distance<D> distance(const vec<D>& p) const {
    double best = std::numeric_limits<double>::infinity();
    vec<D> closest = p;
    for (const auto& f : facets) {
      vec<D> c;
      if constexpr (D == 2)
        c = closest_on_segment<2>(p, vertices[f[0]], vertices[f[1]]);
      else
        c = closest_on_triangle(p, vertices[f[0]], vertices[f[1]], vertices[f[2]]);
      const double d = (p - c).squaredNorm();
      if (d < best) best = d, closest = c;
    }
    const bool in = contains(p);
    const double d = std::sqrt(best);
    vec<D> dir = d > 0.0 ? vec<D>((p - closest) / d) : vec<D>(vec<D>::Zero());
    if (in) dir = -dir;
    return {in ? -d : d, dir};
  }
};

}  // namespace bpcm
