#include <doctest/doctest.h>

#include "approx.hpp"

#include <bpcm/core.hpp>
#include <bpcm/mesh.hpp>
#include <numbers>

using namespace bpcm;

TEST_CASE("dimension traits: torque, spin velocity and rotation state") {
  using d2 = dimension<2>;
  CHECK(d2::torque(vec<2>(1, 0), vec<2>(0, 2)) == bpcm::test::rel(2.0));
  const vec<2> v = d2::spin_velocity(3.0, vec<2>(1, 0));
  CHECK(v.x() == bpcm::test::rel(0.0));
  CHECK(v.y() == bpcm::test::rel(3.0));
  double angle = d2::identity_rotation();
  d2::rotate(angle, 2.0, 0.25);
  CHECK(angle == bpcm::test::rel(0.5));

  using d3 = dimension<3>;
  auto q = d3::identity_rotation();
  d3::rotate(q, Eigen::Vector3d(0, 0, std::numbers::pi), 0.5);  // quarter turn about z
  const Eigen::Vector3d ex = q * Eigen::Vector3d::UnitX();
  CHECK(ex.x() == bpcm::test::rel(0.0).epsilon(1e-12));
  CHECK(ex.y() == bpcm::test::rel(1.0));
  CHECK(q.norm() == bpcm::test::rel(1.0));
  CHECK(d3::ball_volume(1.0) == bpcm::test::rel(4.0 / 3.0 * std::numbers::pi));
  CHECK(d2::ball_volume(2.0) == bpcm::test::rel(4.0 * std::numbers::pi));
  CHECK(d2::contact_area(0.5) == bpcm::test::rel(1.0));
  CHECK(d3::contact_area(1.0) == bpcm::test::rel(std::numbers::pi));
}

TEST_CASE("voigt: tensor round trips and traction") {
  voigt s;
  s << 1, 2, 3, 4, 5, 6;
  const Eigen::Matrix3d t = stress_tensor(s);
  CHECK(t(0, 1) == 6);
  CHECK(t(1, 2) == 4);
  CHECK(t(0, 2) == 5);
  CHECK((stress_voigt(t) - s).norm() == 0.0);
  const Eigen::Matrix3d e = strain_tensor(s);
  CHECK(e(0, 1) == bpcm::test::rel(3.0));
  CHECK((strain_voigt(e) - s).norm() == bpcm::test::rel(0.0));
  const vec<2> f = traction<2>(s, vec<2>(1, 0));
  CHECK(f.x() == 1);
  CHECK(f.y() == 6);
}

TEST_CASE("aabb: overlap is closed, inflation widens") {
  auto a = aabb<2>::around(vec<2>(0, 0), 1.0);
  auto b = aabb<2>::around(vec<2>(2, 0), 1.0);
  CHECK(a.overlaps(b));  // touching
  b = aabb<2>::around(vec<2>(2.1, 0), 1.0);
  CHECK_FALSE(a.overlaps(b));
  a.inflate(0.2);
  CHECK(a.overlaps(b));
  aabb<3> e;
  CHECK(e.empty());
  e.expand(vec<3>(1, 2, 3));
  CHECK_FALSE(e.empty());
}

TEST_CASE("free facets of a two-triangle square are its four outer edges, outward") {
  std::vector<vec<2>> x{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<std::array<bpcm::index, 3>> cells{{0, 1, 2}, {0, 2, 3}};
  const auto facets = free_facets<2>(x, cells);
  REQUIRE(facets.size() == 4);
  for (const auto& f : facets) {
    const vec<2> mid = 0.5 * (x[f.nodes[0]] + x[f.nodes[1]]);
    const vec<2> n = facet_normal<2>(x, f);
    CHECK(n.dot(mid - vec<2>(0.5, 0.5)) > 0.0);
  }
  // Deleting one cell opens the diagonal.
  std::vector<char> alive{1, 0};
  CHECK(free_facets<2>(x, cells, &alive).size() == 3);
}

TEST_CASE("free facets of a tetrahedron point outward whatever its node order") {
  std::vector<vec<3>> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const std::array<bpcm::index, 4> cell :
       {std::array<bpcm::index, 4>{0, 1, 2, 3}, std::array<bpcm::index, 4>{1, 0, 2, 3}}) {
    const auto facets = free_facets<3>(x, {cell});
    REQUIRE(facets.size() == 4);
    const vec<3> centre(0.25, 0.25, 0.25);
    for (const auto& f : facets) CHECK(facet_normal<3>(x, f).dot(x[f.nodes[0]] - centre) > 0.0);
  }
}

TEST_CASE("errors start with bpcm: and carry the value") {
  try {
    require(false, "element ", 7, " is inverted (signed volume ", -0.5, ")");
    FAIL("no throw");
  } catch (const error& e) {
    CHECK(std::string(e.what()) == "bpcm: element 7 is inverted (signed volume -0.5)");
  }
}

TEST_CASE("structured meshes are positively oriented and conforming") {
  const auto r = structured_rectangle(vec<2>(0, 0), vec<2>(2, 1), 4, 2);
  CHECK(r.nodes.size() == 15);
  CHECK(r.cells.size() == 16);
  double area = 0.0;
  for (const auto& c : r.cells) {
    const vec<2> a = r.nodes[c[1]] - r.nodes[c[0]], b = r.nodes[c[2]] - r.nodes[c[0]];
    const double a2 = a.x() * b.y() - a.y() * b.x();
    CHECK(a2 > 0.0);
    area += 0.5 * a2;
  }
  CHECK(area == bpcm::test::rel(2.0));
  CHECK(free_facets<2>(r.nodes, r.cells).size() == 12);  // perimeter edges

  const auto b = structured_box(vec<3>(0, 0, 0), vec<3>(1, 1, 2), 2, 2, 3);
  CHECK(b.cells.size() == 6 * 12);
  double volume = 0.0;
  for (const auto& c : b.cells) {
    const vec<3>& p0 = b.nodes[c[0]];
    const double v6 = (b.nodes[c[1]] - p0).cross(b.nodes[c[2]] - p0).dot(b.nodes[c[3]] - p0);
    CHECK(v6 > 0.0);
    volume += v6 / 6.0;
  }
  CHECK(volume == bpcm::test::rel(2.0));
  // Conforming: boundary triangles are exactly 2 per boundary quad.
  CHECK(free_facets<3>(b.nodes, b.cells).size() == 2 * (2 * (2 * 2) + 2 * (2 * 3) + 2 * (2 * 3)));
}
