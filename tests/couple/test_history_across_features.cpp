// Contact history across mesh features: a particle or a block that slides on from one cell (or
// son facet) of a finely meshed surface to the next keeps its shear force, so it slides and
// sticks as on a surface of one face. Starting the shear spring afresh at every cell boundary
// lowered the friction for the steps it took to load again: a particle sliding down a slope of
// 64 cells went 0.15 % too far in 0.3 s and stopped 0.28 % too far; a block on a bed of 32
// cells slid 0.2 % too far.
#include <doctest/doctest.h>

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/solve/model.hpp>
#include <cmath>
#include <numbers>

#include "model_config.hpp"
#include "scenes/incline_case.hpp"

namespace across_features {
using namespace bpcm;

/// What a particle launched down a slope of `cells` cells did (lock_rotation: it slides).
struct slide {
  double early = 0.0;  ///< s at 0.3 s, while it slides
  double stop = 0.0;   ///< s at 0.6 s, after it stopped (t = v0/|a| = 0.51 s)
  double later = 0.0;  ///< s at 0.8 s, stuck
};

template <int D>
slide particle_down_slope(int cells) {
  model<test::model_config<D, linear_elastic, single_particle>> m;
  // The slope: a slab 1.2 m long (and 0.3 m wide in 3D), turned down by θ = 20° about its
  // upper edge; the particle starts on it at 1 m/s down the slope. φ = 30° > θ: it slows down
  // at g(sinθ − cosθ tanφ) = −1.97 m/s², stops after 0.254 m and sticks.
  const double theta = 20.0 * std::numbers::pi / 180.0, r = 0.02, v0 = 1.0;
  simplex_mesh<D> slope;
  mat<D> turn = mat<D>::Identity();
  if constexpr (D == 2) {
    slope = structured_rectangle(vec<2>(-0.2, -0.1), vec<2>(1.0, 0.0), cells, 1);
    turn = Eigen::Rotation2Dd(-theta).toRotationMatrix();
  } else {
    slope = structured_box(vec<3>(-0.2, -0.15, -0.1), vec<3>(1.0, 0.15, 0.0), cells, 1, 1);
    turn = Eigen::AngleAxisd(theta, vec<3>::UnitY()).toRotationMatrix();
  }
  for (auto& x : slope.nodes) x = turn * x;
  // The slope is fixed: its material only sets the element stable step (soft, so that the
  // contact sets it); the contact table sets the contact's stiffness.
  const linear_elastic::params soft{elastic_moduli::from_young_poisson(1e6, 0.25)};
  m.fix_body(m.add_block(slope, block_material<linear_elastic>{2500.0, soft}, 0));
  const vec<D> down = turn * vec<D>::Unit(0), up = turn * vec<D>::Unit(D - 1);
  m.add_particle((r * up).eval(), r, 2500.0, 0);
  m.particles.v[0] = v0 * down;
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30.0;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  m.settings.lock_rotation = true;
  m.settings.verlet_skin = 0.25 * r;  // speed only (model_settings::verlet_skin)
  m.set_gravity((-9.81 * vec<D>::Unit(D - 1)).eval());
  m.use_stable_time_step();
  const vec<D> x0 = m.particles.x[0];
  auto s = [&] { return (m.particles.x[0] - x0).dot(down); };
  slide out;
  m.run_until(0.3);
  out.early = s();
  m.run_until(0.6);
  out.stop = s();
  m.run_until(0.8);
  out.later = s();
  return out;
}
}  // namespace across_features

// release_only: 3 s here, over 2 min under the sanitizers (the 3D slope's 64 cells); the lighter
// cases of the suite take the same code paths there.
TEST_CASE_TEMPLATE("a particle slides and sticks on a finely meshed slope as on one face" *
                       doctest::test_suite("release_only"),
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  const auto one = across_features::particle_down_slope<D>(1);
  const auto fine = across_features::particle_down_slope<D>(64);
  const double theta = 20.0 * std::numbers::pi / 180.0;
  const double a = 9.81 * (std::sin(theta) - std::cos(theta) * std::tan(std::numbers::pi / 6));
  const double exact = 0.3 + 0.5 * a * 0.09, stop = -0.5 / a;
  MESSAGE(D, "D: s(0.3 s) ", fine.early, " m on 64 cells, ", one.early, " m on one face, ", exact,
          " m exact; stopped at ", fine.stop, " m (", one.stop, " m; v0²/2|a| = ", stop, " m)");
  CHECK(std::abs(one.early / exact - 1.0) < 1e-4);
  CHECK(std::abs(fine.early / one.early - 1.0) < 1e-4);
  CHECK(std::abs(fine.stop / one.stop - 1.0) < 1e-4);
  CHECK(std::abs(one.stop / stop - 1.0) < 1e-3);
  // Stuck: it moves no more than on one face (the elastic sway of its shear spring).
  CHECK(std::abs(fine.later - fine.stop) <= std::abs(one.later - one.stop) * 1.01 + 1e-7);
}

TEST_CASE("a block slides and sticks on a finely meshed bed as on one face (2D)") {
  auto run = [](double slope, double friction, int cells) {
    incline::options o;
    o.slope_deg = slope;
    o.friction_deg = friction;
    o.duration = 0.3;
    o.bed_cells = cells;
    return incline::run<2>(o, [](double, double) {}).s;
  };
  incline::options o;
  o.slope_deg = 30;
  o.friction_deg = 20;
  o.duration = 0.3;
  const double exact = incline::predict(o).distance(o.duration);
  const double one = run(30, 20, 1);
  CHECK(std::abs(one / exact - 1.0) < 1e-3);
  for (const int cells : {32, 128}) {
    const double s = run(30, 20, cells);
    MESSAGE("sliding block: s = ", s, " m on ", cells, " bed cells, ", one, " m on one, ", exact,
            " m exact");
    CHECK(std::abs(s / one - 1.0) < 1e-3);
  }
  // Sticking (θ = 20°, φ = 30°): the settled block creeps no more than on one face.
  const double stuck_one = run(20, 30, 1);
  for (const int cells : {32, 128}) {
    const double s = run(20, 30, cells);
    INFO("stuck block: s = ", s, " m on ", cells, " bed cells, ", stuck_one, " m on one");
    CHECK(std::abs(s) <= std::abs(stuck_one) * 1.1 + 1e-6);
  }
}

TEST_CASE("an undamped block slides on coarse and fine beds at g(sinθ − cosθ tanφ), 3D" *
          doctest::test_suite("release_only")) {
  // Semi-edges between face-to-face facets (couple/semi_spring.hpp, semi_edge_flat_cosine) used
  // to appear and vanish as the block's edges slid over the bed's, and the block went 1.3 % (64
  // bed cells) to 2.1 % (16) too far in 0.3 s.
  incline::options o;
  o.dim = 3;
  o.slope_deg = 30;
  o.friction_deg = 20;
  o.duration = 0.3;
  const double exact = incline::predict(o).distance(o.duration);
  for (const int cells : {4, 16, 64}) {
    o.bed_cells = cells;
    const double s = incline::run<3>(o, [](double, double) {}).s;
    MESSAGE("3D block: s = ", s, " m on ", cells, " bed cells, a t²/2 = ", exact, " m");
    CHECK(std::abs(s / exact - 1.0) < 5e-3);
  }
}
