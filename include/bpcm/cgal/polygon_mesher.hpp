#pragma once
/// \file
/// Triangle meshes of 2D polygonal domains (with holes and several material regions) by CGAL's
/// constrained Delaunay triangulation and Delaunay refinement (Mesh_2: Ruppert/Shewchuk
/// refinement with `Delaunay_mesh_size_criteria_2`).
///
/// The domain is the outer polygon minus the holes. Region polygons inside it split it into
/// materials: a cell gets the id of the smallest region polygon that contains it (so a region
/// nested in another wins inside itself) and `default_region` outside all of them. Interface
/// lines (open polylines: layer boundaries, slip surfaces) and region seeds are the other way to
/// tag: a seed gives its region to the whole part of the domain that the polygons and lines
/// enclose around it, overriding the region polygons there. Every polygon and line edge is a
/// constraint: the mesh conforms to the outer boundary, the holes, the region borders and the
/// interface lines (they are unions of cell edges).

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <numbers>
#include <vector>

#include "bpcm/cgal/requires_cgal.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm::cgal {

/// A closed polygon given by its vertices (either orientation, last vertex not repeated).
using polygon = std::vector<vec<2>>;

/// A material region: cells inside `boundary` get `region` as their cell_region.
struct polygon_region {
  polygon boundary;
  int region = 0;
};

/// A point that tags the part of the domain around it (bounded by constraints) with `region`.
struct region_seed {
  vec<2> point;
  int region = 0;
};

/// Outer boundary, holes (left empty), material regions and interfaces of a 2D domain.
struct polygon_domain {
  polygon outer;
  std::vector<polygon> holes;
  std::vector<polygon_region> regions;
  /// Open polylines that the mesh must follow (at least 2 points each, inside the outer
  /// boundary or on it).
  std::vector<std::vector<vec<2>>> lines;
  std::vector<region_seed> seeds;  ///< applied after the region polygons, in order
  int default_region = 0;          ///< region of cells inside no region polygon
};

/// Size and shape bounds for the refinement.
struct polygon_mesh_criteria {
  /// Upper bound on the longest edge of every triangle; 0 leaves the size free (shape only).
  double max_edge = 0.0;
  /// Lower bound on the smallest angle of every triangle, in degrees. Delaunay refinement is
  /// proven to terminate up to about 20.7° (CGAL's default bound sin²θ = 0.125); it usually
  /// does up to 30°, the largest value accepted. Input corners sharper than the bound keep
  /// their angle.
  double min_angle_deg = 20.0;
};

namespace detail {

using kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using mesh_vertex = CGAL::Delaunay_mesh_vertex_base_2<kernel>;
using mesh_face = CGAL::Delaunay_mesh_face_base_2<kernel>;
using mesh_tds = CGAL::Triangulation_data_structure_2<mesh_vertex, mesh_face>;
// Exact_predicates_tag: region borders may cross each other; CGAL then inserts the crossing.
using mesh_cdt =
    CGAL::Constrained_Delaunay_triangulation_2<kernel, mesh_tds, CGAL::Exact_predicates_tag>;
using mesh_criteria = CGAL::Delaunay_mesh_size_criteria_2<mesh_cdt>;
using point_2 = kernel::Point_2;

inline std::vector<point_2> to_points(const polygon& p) {
  std::vector<point_2> out;
  out.reserve(p.size());
  for (const auto& v : p) out.emplace_back(v.x(), v.y());
  return out;
}

inline void check_polygon(const std::vector<point_2>& p, const char* what, std::size_t which) {
  require(p.size() >= 3, "mesh_polygon: ", what, " ", which, " has ", p.size(),
          " vertices, needs at least 3");
  for (std::size_t i = 0; i < p.size(); ++i)
    require(std::isfinite(p[i].x()) && std::isfinite(p[i].y()), "mesh_polygon: ", what, " ", which,
            " vertex ", i, " is not finite (", p[i].x(), ", ", p[i].y(), ")");
  require(CGAL::is_simple_2(p.begin(), p.end(), kernel()), "mesh_polygon: ", what, " ", which,
          " is not a simple polygon (its edges cross or touch, or a vertex repeats)");
}

/// True when q is strictly inside polygon p.
inline bool inside(const std::vector<point_2>& p, const point_2& q) {
  return CGAL::bounded_side_2(p.begin(), p.end(), q, kernel()) == CGAL::ON_BOUNDED_SIDE;
}

inline bool inside_or_on(const std::vector<point_2>& p, const point_2& q) {
  return CGAL::bounded_side_2(p.begin(), p.end(), q, kernel()) != CGAL::ON_UNBOUNDED_SIDE;
}

inline void insert_loop(mesh_cdt& cdt, const std::vector<point_2>& p) {
  std::vector<mesh_cdt::Vertex_handle> v;
  v.reserve(p.size());
  for (const auto& q : p) v.push_back(cdt.insert(q));
  for (std::size_t i = 0; i < v.size(); ++i) cdt.insert_constraint(v[i], v[(i + 1) % v.size()]);
}

}  // namespace detail

/// Meshes `domain` into counter-clockwise triangles meeting `criteria`; cell_region holds the
/// region of each cell. The same input gives the same mesh (node and cell numbering included).
inline simplex_mesh<2> mesh_polygon(const polygon_domain& domain,
                                    const polygon_mesh_criteria& criteria = {}) {
  using namespace detail;
  require(std::isfinite(criteria.max_edge) && criteria.max_edge >= 0.0,
          "mesh_polygon: max_edge must be finite and >= 0 (0: no size bound), got ",
          criteria.max_edge);
  require(criteria.min_angle_deg >= 0.0 && criteria.min_angle_deg <= 30.0,
          "mesh_polygon: min_angle_deg must lie in [0, 30] (refinement may not terminate "
          "beyond), got ",
          criteria.min_angle_deg);

  const auto outer = to_points(domain.outer);
  check_polygon(outer, "outer boundary", 0);
  std::vector<std::vector<point_2>> holes, regions;
  for (std::size_t h = 0; h < domain.holes.size(); ++h) {
    holes.push_back(to_points(domain.holes[h]));
    check_polygon(holes.back(), "hole", h);
    for (const auto& q : holes.back())
      require(inside(outer, q), "mesh_polygon: hole ", h, " vertex (", q.x(), ", ", q.y(),
              ") is not strictly inside the outer boundary");
  }
  std::vector<double> region_area;
  for (std::size_t r = 0; r < domain.regions.size(); ++r) {
    regions.push_back(to_points(domain.regions[r].boundary));
    check_polygon(regions.back(), "region polygon", r);
    for (const auto& q : regions.back())
      require(inside_or_on(outer, q), "mesh_polygon: region polygon ", r, " vertex (", q.x(), ", ",
              q.y(), ") lies outside the outer boundary");
    region_area.push_back(
        std::abs(CGAL::polygon_area_2(regions.back().begin(), regions.back().end(), kernel())));
  }

  std::vector<std::vector<point_2>> lines;
  for (std::size_t l = 0; l < domain.lines.size(); ++l) {
    lines.push_back(to_points(domain.lines[l]));
    require(lines.back().size() >= 2, "mesh_polygon: interface line ", l, " has ",
            lines.back().size(), " points, needs at least 2");
    for (const auto& q : lines.back())
      require(std::isfinite(q.x()) && std::isfinite(q.y()) && inside_or_on(outer, q),
              "mesh_polygon: interface line ", l, " point (", q.x(), ", ", q.y(),
              ") is not inside the outer boundary");
  }

  mesh_cdt cdt;
  insert_loop(cdt, outer);
  for (const auto& h : holes) insert_loop(cdt, h);
  for (const auto& r : regions) insert_loop(cdt, r);
  for (const auto& l : lines) {
    auto previous = cdt.insert(l.front());
    for (std::size_t i = 1; i < l.size(); ++i) {
      const auto next = cdt.insert(l[i]);
      if (next != previous) cdt.insert_constraint(previous, next);
      previous = next;
    }
  }

  // The domain is marked face by face before refinement (faces lie entirely on one side of
  // every constraint, so their centroid decides); the mesher keeps the marks on new faces.
  auto centroid = [](mesh_cdt::Face_handle f) {
    return CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
  };
  auto in_domain = [&](const point_2& c) {
    if (!inside(outer, c)) return false;
    for (const auto& h : holes)
      if (inside(h, c)) return false;
    return true;
  };
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
    f->set_in_domain(!cdt.is_infinite(f) && in_domain(centroid(f)));

  const double angle = criteria.min_angle_deg * std::numbers::pi / 180.0;
  const double shape_bound = std::sin(angle) * std::sin(angle);  // CGAL's B = sin²(θmin)
  CGAL::refine_Delaunay_mesh_2(cdt, mesh_criteria(shape_bound, criteria.max_edge), true);

  simplex_mesh<2> out;
  std::map<mesh_cdt::Vertex_handle, index> node_of;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->is_in_domain())
      for (int k = 0; k < 3; ++k) node_of.emplace(f->vertex(k), no_index);
  // Nodes in the triangulation's vertex order, which depends only on the input.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    const auto it = node_of.find(v);
    if (it == node_of.end()) continue;
    it->second = static_cast<index>(out.nodes.size());
    out.nodes.emplace_back(v->point().x(), v->point().y());
  }
  std::map<mesh_cdt::Face_handle, index> cell_of;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    cell_of.emplace(f, static_cast<index>(out.cells.size()));
    std::array<index, 3> cell{node_of[f->vertex(0)], node_of[f->vertex(1)], node_of[f->vertex(2)]};
    const vec<2> a = out.nodes[cell[1]] - out.nodes[cell[0]];
    const vec<2> b = out.nodes[cell[2]] - out.nodes[cell[0]];
    if (a.x() * b.y() - a.y() * b.x() < 0.0) std::swap(cell[1], cell[2]);
    out.cells.push_back(cell);
    const point_2 c = centroid(f);
    int region = domain.default_region;
    bool found = false;
    double smallest = 0.0;
    for (std::size_t r = 0; r < regions.size(); ++r)
      if ((!found || region_area[r] < smallest) && inside(regions[r], c)) {
        region = domain.regions[r].region;
        smallest = region_area[r];
        found = true;
      }
    out.cell_region.push_back(region);
  }
  require(!out.cells.empty(), "mesh_polygon: the domain is empty (holes cover the outer boundary)");

  // Seeds: flood the faces reachable from the seed's face without crossing a constraint.
  for (std::size_t s = 0; s < domain.seeds.size(); ++s) {
    const vec<2>& p = domain.seeds[s].point;
    require(p.allFinite(), "mesh_polygon: seed ", s, " is not finite");
    const auto start = cdt.locate(point_2(p.x(), p.y()));
    require(start != nullptr && !cdt.is_infinite(start) && start->is_in_domain() &&
                in_domain(point_2(p.x(), p.y())),
            "mesh_polygon: seed ", s, " at (", p.x(), ", ", p.y(),
            ") is not inside the domain (outside the outer boundary or in a hole)");
    std::vector<mesh_cdt::Face_handle> stack{start};
    std::vector<char> done(out.cells.size(), 0);
    done[cell_of.at(start)] = 1;
    while (!stack.empty()) {
      const auto f = stack.back();
      stack.pop_back();
      out.cell_region[cell_of.at(f)] = domain.seeds[s].region;
      for (int k = 0; k < 3; ++k) {
        const auto g = f->neighbor(k);
        if (cdt.is_constrained({f, k}) || !g->is_in_domain()) continue;
        char& seen = done[cell_of.at(g)];
        if (!seen) {
          seen = 1;
          stack.push_back(g);
        }
      }
    }
  }
  return out;
}

}  // namespace bpcm::cgal
