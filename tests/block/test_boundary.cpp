// Gravity, damping and prescribed-velocity boundary conditions of the block solver.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>

#include "bpcm/block.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/law.hpp"
#include "bpcm/law/damping.hpp"
#include "bpcm/mesh/structured.hpp"

namespace {

bpcm::block_material<bpcm::linear_elastic> soft_rock() {
  return {2000.0, {bpcm::elastic_moduli::from_young_poisson(1e8, 0.25)}};
}

}  // namespace

TEST_CASE("damping policies") {
  static_assert(bpcm::damping_policy<bpcm::no_damping>);
  static_assert(bpcm::damping_policy<bpcm::local_damping>);
  const bpcm::local_damping d(0.8);
  // F_damp = −α|F| sign(v): a force along the motion is reduced, one against it increased.
  CHECK(d.damp(10.0, 1.0) == bpcm::test::rel(2.0));
  CHECK(d.damp(10.0, -1.0) == bpcm::test::rel(18.0));
  CHECK(d.damp(-10.0, 1.0) == bpcm::test::rel(-18.0));
  CHECK(d.damp(10.0, 0.0) == 10.0);
  CHECK(bpcm::no_damping{}.damp(3.0, 1.0) == 3.0);
  CHECK_THROWS_AS(bpcm::local_damping(1.0), bpcm::error);
}

TEST_CASE("free fall under gravity: exact without damping, slowed by (1 - alpha) with it") {
  for (double alpha : {0.0, 0.5}) {
    bpcm::block_system<bpcm::tri3, bpcm::linear_elastic, bpcm::local_damping> sys{
        bpcm::local_damping(alpha)};
    sys.add_body(bpcm::structured_rectangle({0, 0}, {1, 1}, 3, 3), soft_rock());
    sys.gravity = bpcm::vec<2>(0, -9.81);
    const double dt = 0.5 * sys.critical_time_step();
    const int steps = 200;
    for (int i = 0; i < steps; ++i) sys.step(dt);
    // Rigid free fall: no strain, so the only force is m g; leap-frog integrates it exactly.
    // The first step starts at rest (sign v = 0) and is not damped; every later one loses α.
    const double expected = -9.81 * dt * (1.0 + (1.0 - alpha) * (steps - 1));
    for (bpcm::index i = 0; i < sys.nodes.size(); ++i)
      CHECK(sys.nodes.v[i].y() == bpcm::test::rel(expected).epsilon(1e-9));
    for (const auto& s : sys.elements.stress) CHECK(s.norm() < 1e-6);
  }
}

TEST_CASE("column under gravity settles with its weight on the base (local damping)") {
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic, bpcm::local_damping> sys{
      bpcm::local_damping(0.8)};
  const double h = 2.0, w = 0.5;
  sys.add_body(bpcm::structured_rectangle({0, 0}, {w, h}, 2, 8), soft_rock());
  sys.gravity = bpcm::vec<2>(0, -9.81);
  const auto base =
      bpcm::select_nodes(sys.nodes, [](const bpcm::vec<2>& x) { return x.y() < 1e-9; });
  const auto sides = bpcm::select_nodes(
      sys.nodes, [w](const bpcm::vec<2>& x) { return x.x() < 1e-9 || x.x() > w - 1e-9; });
  bpcm::fix_nodes(sys.nodes, base);
  bpcm::prescribe_component(sys.nodes, sides, 0, 0.0);  // lateral rollers
  const double dt = 0.8 * sys.critical_time_step();
  for (int i = 0; i < 6000; ++i) sys.step(dt);
  // The base supports the whole weight: Σ f_y on the base nodes (their own weight included).
  const double weight = 2000.0 * w * h * 9.81;
  CHECK(bpcm::force_sum(sys.nodes, base, 1) == bpcm::test::rel(-weight).epsilon(1e-3));
  // Far from the ends, σyy grows linearly with depth: −ρ g (h − y) (1D strain under rollers).
  for (bpcm::index e = 0; e < sys.elements.size(); ++e) {
    double yc = 0.0;
    for (auto id : sys.elements.nodes[e]) yc += sys.nodes.x0[id].y() / 3.0;
    if (yc > 0.5 && yc < 1.5)
      CHECK(sys.elements.stress[e][1] == bpcm::test::rel(-2000.0 * 9.81 * (h - yc)).epsilon(0.02));
  }
  // Fixed nodes stay where they were.
  for (auto i : base) CHECK((sys.nodes.x[i] - sys.nodes.x0[i]).norm() == 0.0);
}
