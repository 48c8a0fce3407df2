// CGAL meshing: 2D polygons with holes and regions (constrained Delaunay refinement) and 3D
// Delaunay tetrahedra of point sets and convex polyhedra. One translation unit, since the CGAL
// headers dominate the build time.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <bpcm/cgal.hpp>
#include <bpcm/core.hpp>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

using bpcm::vec;
using bpcm::cgal::polygon;

namespace {

using idx = bpcm::index;

double triangle_area(const bpcm::simplex_mesh<2>& m, idx c) {
  const auto& n = m.cells[c];
  const vec<2> a = m.nodes[n[1]] - m.nodes[n[0]], b = m.nodes[n[2]] - m.nodes[n[0]];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

double tet_volume(const bpcm::simplex_mesh<3>& m, idx c) {
  const auto& n = m.cells[c];
  return (m.nodes[n[1]] - m.nodes[n[0]])
             .cross(m.nodes[n[2]] - m.nodes[n[0]])
             .dot(m.nodes[n[3]] - m.nodes[n[0]]) /
         6.0;
}

double polygon_area(const polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const vec<2>& u = p[i];
    const vec<2>& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * std::abs(a);
}

double polygon_perimeter(const polygon& p) {
  double l = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) l += (p[(i + 1) % p.size()] - p[i]).norm();
  return l;
}

/// Distance from q to the closed polyline of p.
double distance_to_polygon(const polygon& p, const vec<2>& q) {
  double d = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const vec<2>& a = p[i];
    const vec<2> e = p[(i + 1) % p.size()] - a;
    const double t = std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    d = std::min(d, (a + t * e - q).norm());
  }
  return d;
}

bool point_in_polygon(const polygon& p, const vec<2>& q) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[i].y() > q.y()) != (p[j].y() > q.y()) &&
        q.x() < (p[j].x() - p[i].x()) * (q.y() - p[i].y()) / (p[j].y() - p[i].y()) + p[i].x())
      in = !in;
  return in;
}

polygon rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

polygon circle(vec<2> c, double r, int n) {
  polygon p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    p.emplace_back(c.x() + r * std::cos(t), c.y() + r * std::sin(t));
  }
  return p;
}

struct quality {
  double min_angle_deg = 180.0, max_edge = 0.0;
};

quality measure_quality(const bpcm::simplex_mesh<2>& m) {
  quality q;
  for (const auto& c : m.cells)
    for (int k = 0; k < 3; ++k) {
      const vec<2> a = m.nodes[c[(k + 1) % 3]] - m.nodes[c[k]];
      const vec<2> b = m.nodes[c[(k + 2) % 3]] - m.nodes[c[k]];
      const double angle = std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
      q.min_angle_deg = std::min(q.min_angle_deg, angle * 180.0 / std::numbers::pi);
      q.max_edge = std::max(q.max_edge, a.norm());
    }
  return q;
}

/// Checks that the free edges of `m` are exactly the edges along `loops`: each lies on a loop,
/// their count equals the number of mesh nodes on the loops (closed loops: one edge per node),
/// and their total length equals the loops' perimeter.
void check_boundary(const bpcm::simplex_mesh<2>& m, const std::vector<polygon>& loops) {
  const auto free = bpcm::free_facets<2>(m.nodes, m.cells);
  auto on_loops = [&](const vec<2>& q) {
    for (const auto& l : loops)
      if (distance_to_polygon(l, q) < 1e-12) return true;
    return false;
  };
  double length = 0.0, perimeter = 0.0;
  for (const auto& f : free) {
    const vec<2>& a = m.nodes[f.nodes[0]];
    const vec<2>& b = m.nodes[f.nodes[1]];
    CHECK(on_loops(a));
    CHECK(on_loops(0.5 * (a + b)));
    length += (b - a).norm();
  }
  std::size_t boundary_nodes = 0;
  for (const auto& x : m.nodes) boundary_nodes += on_loops(x) ? 1 : 0;
  for (const auto& l : loops) perimeter += polygon_perimeter(l);
  CHECK(free.size() == boundary_nodes);
  CHECK(length == bpcm::test::rel(perimeter).epsilon(1e-12));
}

}  // namespace

TEST_CASE("mesh_polygon: a rectangle meets the size and angle bounds and keeps its area") {
  bpcm::cgal::polygon_domain domain;
  domain.outer = rectangle(0.0, 0.0, 2.0, 1.0);
  const auto m = bpcm::cgal::mesh_polygon(domain, {0.1, 25.0});
  REQUIRE(m.cells.size() > 400);
  double area = 0.0, smallest = 1e300;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c) {
    area += triangle_area(m, c);
    smallest = std::min(smallest, triangle_area(m, c));
  }
  CHECK(smallest > 0.0);  // all counter-clockwise
  CHECK(area == bpcm::test::rel(2.0).epsilon(1e-12));
  const auto q = measure_quality(m);
  CHECK(q.min_angle_deg >= 25.0 - 1e-9);
  CHECK(q.max_edge <= 0.1 * (1 + 1e-12));
  CHECK(m.cell_region == std::vector<int>(m.cells.size(), 0));
  check_boundary(m, {domain.outer});
  MESSAGE("rectangle: " << m.cells.size() << " triangles, min angle " << q.min_angle_deg
                        << " deg, max edge " << q.max_edge);
}

TEST_CASE("mesh_polygon: hole, nested regions, per-region areas, conforming borders") {
  // Outer 4 x 2; region 1 the left half with region 2 (a square) nested in it; a circular hole
  // in the right half; the rest of the right half is the default region 3.
  bpcm::cgal::polygon_domain domain;
  domain.outer = rectangle(0.0, 0.0, 4.0, 2.0);
  const polygon hole = circle({3.0, 1.0}, 0.5, 24);
  const polygon left = rectangle(0.0, 0.0, 2.0, 2.0);
  const polygon inner = rectangle(0.5, 0.5, 1.2, 1.4);
  domain.holes = {hole};
  // The nested region is listed first: the smallest containing polygon wins, not the order.
  domain.regions = {{inner, 2}, {left, 1}};
  domain.default_region = 3;
  const auto m = bpcm::cgal::mesh_polygon(domain, {0.15, 28.0});

  std::map<int, double> area;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c) {
    CHECK(triangle_area(m, c) > 0.0);
    area[m.region(c)] += triangle_area(m, c);
    const auto& n = m.cells[c];
    const vec<2> centroid = (m.nodes[n[0]] + m.nodes[n[1]] + m.nodes[n[2]]) / 3.0;
    CHECK_FALSE(point_in_polygon(hole, centroid));  // the hole stays empty
    // Region borders are mesh edges: every node of a cell is inside or on its region polygon.
    const polygon& own = m.region(c) == 2 ? inner : m.region(c) == 1 ? left : domain.outer;
    for (idx k : n)
      CHECK((point_in_polygon(own, m.nodes[k]) || distance_to_polygon(own, m.nodes[k]) < 1e-12));
  }
  REQUIRE(area.size() == 3);
  CHECK(area[2] == bpcm::test::rel(polygon_area(inner)).epsilon(1e-12));
  CHECK(area[1] == bpcm::test::rel(polygon_area(left) - polygon_area(inner)).epsilon(1e-12));
  CHECK(area[3] == bpcm::test::rel(4.0 - polygon_area(hole)).epsilon(1e-12));
  const auto q = measure_quality(m);
  CHECK(q.min_angle_deg >= 28.0 - 1e-9);
  CHECK(q.max_edge <= 0.15 * (1 + 1e-12));
  check_boundary(m, {domain.outer, hole});
  MESSAGE("hole + regions: " << m.cells.size() << " triangles, min angle " << q.min_angle_deg);
}

TEST_CASE("mesh_polygon: shape-only refinement of an L-shape at 30 degrees, deterministic") {
  bpcm::cgal::polygon_domain domain;
  domain.outer = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const auto a = bpcm::cgal::mesh_polygon(domain, {0.0, 30.0});
  CHECK(measure_quality(a).min_angle_deg >= 30.0 - 1e-9);
  double area = 0.0;
  for (idx c = 0; c < static_cast<idx>(a.cells.size()); ++c) area += triangle_area(a, c);
  CHECK(area == bpcm::test::rel(3.0).epsilon(1e-12));
  check_boundary(a, {domain.outer});

  domain.holes = {circle({0.5, 0.5}, 0.2, 12)};
  const auto b1 = bpcm::cgal::mesh_polygon(domain, {0.05, 20.0});
  const auto b2 = bpcm::cgal::mesh_polygon(domain, {0.05, 20.0});
  REQUIRE(b1.nodes.size() == b2.nodes.size());
  CHECK(b1.cells == b2.cells);
  CHECK(b1.cell_region == b2.cell_region);
  bool same_nodes = true;
  for (std::size_t n = 0; n < b1.nodes.size(); ++n) same_nodes &= b1.nodes[n] == b2.nodes[n];
  CHECK(same_nodes);
}

TEST_CASE("mesh_polygon: bad input is rejected with the entity and value") {
  using bpcm::cgal::mesh_polygon;
  bpcm::cgal::polygon_domain d;
  d.outer = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};  // a bow tie
  CHECK_THROWS_WITH(mesh_polygon(d), doctest::Contains("outer boundary 0 is not a simple polygon"));
  d.outer = {{0, 0}, {1, 0}};
  CHECK_THROWS_WITH(mesh_polygon(d), doctest::Contains("has 2 vertices, needs at least 3"));
  d.outer = rectangle(0, 0, 1, 1);
  CHECK_THROWS_WITH(mesh_polygon(d, {0.1, 35.0}),
                    doctest::Contains("min_angle_deg must lie in [0, 30]"));
  CHECK_THROWS_WITH(mesh_polygon(d, {-1.0, 20.0}),
                    doctest::Contains("max_edge must be finite and >= 0"));
  d.holes = {rectangle(0.5, 0.5, 1.5, 0.8)};
  CHECK_THROWS_WITH(mesh_polygon(d), doctest::Contains("hole 0 vertex (1.5, 0.5"));
  d.holes.clear();
  d.regions = {{rectangle(-0.5, 0.2, 0.5, 0.8), 4}};
  CHECK_THROWS_WITH(mesh_polygon(d), doctest::Contains("region polygon 0 vertex (-0.5, 0.2"));
}

TEST_CASE("delaunay_tetrahedra: a lattice of points fills its convex hull") {
  std::vector<vec<3>> points;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) points.emplace_back(i / 3.0, 0.5 * j / 3.0, 2.0 * k / 3.0);
  const auto m = bpcm::cgal::delaunay_tetrahedra(points);
  CHECK(m.nodes.size() == points.size());
  double volume = 0.0, smallest = 1e300;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c) {
    volume += tet_volume(m, c);
    smallest = std::min(smallest, tet_volume(m, c));
  }
  CHECK(smallest > 1e-6);  // positive, no slivers on a lattice
  CHECK(volume == bpcm::test::rel(1.0).epsilon(1e-12));
  double area = 0.0;
  for (const auto& f : bpcm::free_facets<3>(m.nodes, m.cells))
    area += 0.5 * (m.nodes[f.nodes[1]] - m.nodes[f.nodes[0]])
                      .cross(m.nodes[f.nodes[2]] - m.nodes[f.nodes[0]])
                      .norm();
  CHECK(area == bpcm::test::rel(2 * (0.5 + 2.0 + 1.0)).epsilon(1e-12));

  std::vector<vec<3>> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  CHECK_THROWS_WITH(bpcm::cgal::delaunay_tetrahedra(flat), doctest::Contains("span only 2"));
  std::vector<vec<3>> twice{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
  CHECK_THROWS_WITH(bpcm::cgal::delaunay_tetrahedra(twice),
                    doctest::Contains("points 1 and 4 coincide"));
}

namespace {

struct tet_summary {
  double volume = 0.0, smallest = 1e300, area = 0.0, max_edge = 0.0;
};

tet_summary summarize(const bpcm::simplex_mesh<3>& m) {
  tet_summary s;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c) {
    s.volume += tet_volume(m, c);
    s.smallest = std::min(s.smallest, tet_volume(m, c));
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        s.max_edge = std::max(s.max_edge, (m.nodes[m.cells[c][i]] - m.nodes[m.cells[c][j]]).norm());
  }
  for (const auto& f : bpcm::free_facets<3>(m.nodes, m.cells))
    s.area += 0.5 * (m.nodes[f.nodes[1]] - m.nodes[f.nodes[0]])
                        .cross(m.nodes[f.nodes[2]] - m.nodes[f.nodes[0]])
                        .norm();
  return s;
}

}  // namespace

TEST_CASE("mesh_convex_polyhedron: a box and an octahedron") {
  const std::vector<vec<3>> box{{0, 0, 0},   {1, 0, 0},   {1, 0.5, 0},   {0, 0.5, 0},
                                {0, 0, 0.4}, {1, 0, 0.4}, {1, 0.5, 0.4}, {0, 0.5, 0.4}};
  const auto t0 = std::chrono::steady_clock::now();
  const auto m = bpcm::cgal::mesh_convex_polyhedron(box, 0.1, 7);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto s = summarize(m);
  CHECK(s.smallest > 0.0);
  CHECK(s.volume == bpcm::test::rel(0.2).epsilon(1e-12));
  CHECK(s.area == bpcm::test::rel(2 * (0.5 + 0.4 + 0.2)).epsilon(1e-12));
  CHECK(s.max_edge <= 2.0 * 0.1);
  CHECK(m.cell_region == std::vector<int>(m.cells.size(), 7));
  MESSAGE("box: " << m.nodes.size() << " nodes, " << m.cells.size() << " tets, min volume "
                  << s.smallest << ", max edge " << s.max_edge << ", " << seconds << " s");
  const auto again = bpcm::cgal::mesh_convex_polyhedron(box, 0.1, 7);
  CHECK(again.cells == m.cells);

  // Slanted faces: |x| + |y| + |z| <= 1, volume 4/3, surface 4√3.
  const std::vector<vec<3>> octahedron{{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                       {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  const auto o = bpcm::cgal::mesh_convex_polyhedron(octahedron, 0.2);
  const auto so = summarize(o);
  CHECK(so.smallest > 1e-9 * std::pow(so.max_edge, 3));
  CHECK(so.volume == bpcm::test::rel(4.0 / 3.0).epsilon(1e-12));
  CHECK(so.area == bpcm::test::rel(4.0 * std::sqrt(3.0)).epsilon(1e-12));
  for (const auto& f : bpcm::free_facets<3>(o.nodes, o.cells))
    for (idx n : f.nodes) CHECK(o.nodes[n].lpNorm<1>() == bpcm::test::rel(1.0).epsilon(1e-12));
  CHECK(so.max_edge <= 2.0 * 0.2);
  MESSAGE("octahedron: " << o.cells.size() << " tets, min volume " << so.smallest << ", max edge "
                         << so.max_edge);

  CHECK_THROWS_WITH(bpcm::cgal::mesh_convex_polyhedron(box, 0.0),
                    doctest::Contains("spacing must be > 0, got 0"));
}

TEST_CASE("mesh_polygon: the slope of docs/meshing.md") {
  bpcm::cgal::polygon_domain slope;
  slope.outer = {{0, 0}, {100, 0}, {100, 40}, {60, 40}, {20, 10}, {0, 10}};
  slope.holes = {{{70, 20}, {75, 20}, {75, 24}, {70, 24}}};
  slope.regions = {{{{0, 0}, {100, 0}, {100, 5}, {0, 5}}, 2}};
  slope.default_region = 1;
  const auto m = bpcm::cgal::mesh_polygon(slope, {.max_edge = 2.0, .min_angle_deg = 25.0});
  std::map<int, double> area;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c)
    area[m.region(c)] += triangle_area(m, c);
  CHECK(area[2] == bpcm::test::rel(500.0).epsilon(1e-12));
  CHECK(area[1] == bpcm::test::rel(polygon_area(slope.outer) - 500.0 - 20.0).epsilon(1e-12));
  CHECK(measure_quality(m).max_edge <= 2.0 * (1 + 1e-12));
  check_boundary(m, {slope.outer, slope.holes[0]});
  MESSAGE("slope: " << m.cells.size() << " triangles");
}

TEST_CASE("mesh_polygon: an interface line and seeds tag the two sides of a slip surface") {
  bpcm::cgal::polygon_domain d;
  d.outer = rectangle(0.0, 0.0, 4.0, 2.0);
  d.lines = {{{0.0, 1.5}, {2.0, 1.0}, {4.0, 0.2}}};  // from the left edge to the right edge
  d.seeds = {{{0.5, 1.9}, 5}, {{3.0, 0.1}, 6}};
  d.default_region = 9;
  const auto m = bpcm::cgal::mesh_polygon(d, {0.2, 25.0});
  std::map<int, double> area;
  for (idx c = 0; c < static_cast<idx>(m.cells.size()); ++c)
    area[m.region(c)] += triangle_area(m, c);
  const double below = polygon_area({{0, 0}, {4, 0}, {4, 0.2}, {2, 1.0}, {0, 1.5}});
  REQUIRE(area.size() == 2);  // no cell left in the default region
  CHECK(area[6] == bpcm::test::rel(below).epsilon(1e-12));
  CHECK(area[5] == bpcm::test::rel(8.0 - below).epsilon(1e-12));
  check_boundary(m, {d.outer});  // the line is inside: it adds no free edges

  d.seeds = {{{5.0, 1.0}, 1}};
  CHECK_THROWS_WITH(bpcm::cgal::mesh_polygon(d),
                    doctest::Contains("seed 0 at (5, 1) is not inside the domain"));
  d.seeds.clear();
  d.lines = {{{1.0, 1.0}}};
  CHECK_THROWS_WITH(bpcm::cgal::mesh_polygon(d),
                    doctest::Contains("interface line 0 has 1 points"));
}
