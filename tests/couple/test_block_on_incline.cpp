// A block on a fixed incline through semi-spring contacts (examples/block_on_incline): sliding
// with s = a t²/2, holding by friction, holding by a bonded interface, and a brittle bond that
// breaks above its strength (then the acceleration is the frictional one).
#include <doctest/doctest.h>

#include <cmath>

#include "scenes/incline_case.hpp"

namespace {

template <int D>
double slide(incline::options o) {
  o.dim = D;
  return incline::run<D>(o, [](double, double) {}).s;
}

incline::options case_of(double slope, double friction, double cohesion) {
  incline::options o;
  o.slope_deg = slope;
  o.friction_deg = friction;
  o.cohesion = cohesion;
  o.duration = 0.3;
  return o;
}

template <int D>
void check_all() {
  SUBCASE("frictional sliding: s = a t²/2 within 1 %") {
    const incline::options o = case_of(30, 20, 0);
    const incline::prediction p = incline::predict(o);
    REQUIRE_FALSE(p.holds());
    const double s = slide<D>(o), s_exact = p.distance(o.duration);
    INFO(D, "D: s = ", s, ", a t²/2 = ", s_exact);
    CHECK(std::abs(s / s_exact - 1.0) < 0.01);
  }
  SUBCASE("friction holds the block when tanθ < tanφj") {
    const incline::options o = case_of(20, 30, 0);
    REQUIRE(incline::predict(o).holds());
    const double s = slide<D>(o);
    INFO(D, "D: s = ", s);
    // Sliding freely it would go ½ g sin20° t² = 0.15 m; elastic adjustment after settle is mm.
    CHECK(std::abs(s) < 2e-3);
  }
  SUBCASE("a bonded interface holds a block that friction alone lets slide") {
    const incline::options o = case_of(30, 20, 20e3);
    REQUIRE_FALSE(incline::predict(case_of(30, 20, 0)).holds());
    REQUIRE(incline::predict(o).holds());
    const double s = slide<D>(o);
    INFO(D, "D: s = ", s);
    CHECK(std::abs(s) < 1e-4);
  }
  SUBCASE("a bond weaker than the load breaks: then the block slides with the frictional a") {
    const incline::options o = case_of(30, 20, 1e3);
    const incline::prediction p = incline::predict(o);
    REQUIRE_FALSE(p.holds());
    const double s = slide<D>(o), s_friction = p.distance(o.duration);
    // The cohesion that kept acting would give a − cj A/m (Eq. of the issue): far off.
    const double a_kept = p.frictional_acceleration - o.cohesion * p.area / p.mass;
    const double s_kept = 0.5 * a_kept * o.duration * o.duration;
    INFO(D, "D: s = ", s, ", frictional ", s_friction, ", with lasting cohesion ", s_kept);
    CHECK(std::abs(s / s_friction - 1.0) < 0.01);
    CHECK(std::abs(s / s_kept - 1.0) > 0.1);
  }
}

}  // namespace

TEST_CASE("block on an incline by semi-springs, 2D") {
  check_all<2>();
}
TEST_CASE("block on an incline by semi-springs and semi-edges, 3D" *
          doctest::test_suite("release_only")) {
  check_all<3>();
}

TEST_CASE("bond_bodies rejects a bad body pair") {
  bpcm::model<incline::config<2>> m;
  m.add_block(
      bpcm::structured_rectangle({0, 0}, {1, 1}, 1, 1),
      {2500.0, bpcm::linear_elastic::params{bpcm::elastic_moduli::from_young_poisson(1e8, 0.25)}},
      0);
  CHECK_THROWS_WITH(m.bond_bodies(0, 0), doctest::Contains("bond_bodies: bad body pair (0, 0)"));
  CHECK_THROWS_WITH(m.bond_bodies(0, 3), doctest::Contains("for 1 bodies"));
}
