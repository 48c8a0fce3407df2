// A square block tumbling down a frictional slope onto a floor (2D, elastic tri3 blocks, brittle
// Mohr–Coulomb contacts with restitution): on a 50° slope it tips over instead of sliding
// (tan 50° > 1, its width over its height, and φ = 55° holds it against sliding), turns over and
// over down the slope, lands on the floor and comes to rest. Every element must stay right side out
// (a step that inverts an element throws) and the energy budget must not gain energy.
#include <doctest/doctest.h>

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/energy_budget.hpp>
#include <bpcm/solve/model.hpp>
#include <cmath>
#include <numbers>

#include "model_config.hpp"

namespace tumbling {
using namespace bpcm;
using config = test::model_config<2, linear_elastic, single_particle>;

template <class Mesh>
void rotate(Mesh& mesh, double angle) {
  const Eigen::Rotation2Dd r(angle);
  for (auto& x : mesh.nodes) x = r * x;
}
}  // namespace tumbling

TEST_CASE("a block tumbling down a slope onto a floor comes to rest, right side out" *
          doctest::test_suite("release_only")) {
  using namespace bpcm;
  using tumbling::config;
  const double theta = 50.0 * std::numbers::pi / 180.0, length = 3.0;
  model<config> m;
  const linear_elastic::params rock{elastic_moduli::from_young_poisson(1e8, 0.25)};
  block_material<linear_elastic> ground{2500.0, rock}, block{2500.0, rock};
  block.damping_ratio = 0.5;  // the element viscosity of the landslide examples
  // The slope's surface runs from the origin down to (L cos θ, −L sin θ), the floor on from there.
  auto slope = structured_rectangle(vec<2>(-0.5, -0.2), vec<2>(length, 0.0), 14, 1);
  tumbling::rotate(slope, -theta);
  const vec<2> toe(length * std::cos(theta), -length * std::sin(theta));
  const auto floor =
      structured_rectangle(vec<2>(toe.x(), toe.y() - 0.3), vec<2>(toe.x() + 6.0, toe.y()), 24, 1);
  // The block: 0.2 m square, standing on the slope 0.3 m from its top.
  auto tall = structured_rectangle(vec<2>(0.3, 0.0), vec<2>(0.5, 0.2), 2, 2);
  tumbling::rotate(tall, -theta);
  const bpcm::index slope_body = m.add_block(slope, ground, 0);
  const bpcm::index floor_body = m.add_block(floor, ground, 0);
  const bpcm::index body = m.add_block(tall, block, 1);
  m.fix_body(slope_body);
  m.fix_body(floor_body);
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 55.0;
  c.restitution = 0.3;
  for (int a : {0, 1})
    for (int b : {0, 1}) m.set_contact(a, b, brittle_mohr_coulomb::from(c));
  m.set_gravity(vec<2>(0.0, -9.81));
  m.use_stable_time_step();
  const auto& nodes = m.blocks.nodes;
  const auto& b = m.blocks.bodies[body];
  auto centroid = [&] {
    vec<2> s = vec<2>::Zero();
    for (bpcm::index i = b.first_node; i < b.first_node + b.node_count; ++i) s += nodes.x[i];
    return vec<2>(s / static_cast<double>(b.node_count));
  };
  // The turn of the block: the angle its bottom edge has swept, step by step.
  const bpcm::index n0 = b.first_node, n1 = b.first_node + 1;
  vec<2> edge = nodes.x[n1] - nodes.x[n0];
  double turned = 0.0;
  energy_budget<2> budget(0);
  double worst_gain = 0.0;
  auto track = [&](const auto& model) {
    const vec<2> now = model.blocks.nodes.x[n1] - model.blocks.nodes.x[n0];
    turned += std::atan2(edge.x() * now.y() - edge.y() * now.x(), edge.dot(now));
    edge = now;
    const energy_row& r = budget.current();
    worst_gain =
        std::max(worst_gain, r.accounted() - r.work_supports - budget.initial().mechanical());
  };
  const vec<2> start = centroid();
  REQUIRE_NOTHROW(m.run_until(5.0, budget, track));
  const vec<2> end = centroid();
  const double released = budget.initial().potential - budget.current().potential;
  INFO("centroid ", start.transpose(), " -> ", end.transpose(), ", turned ", turned,
       " rad, kinetic ", m.kinetic_energy(), " J of ", released, " J released, worst gain ",
       worst_gain, " J of scale ", budget.scale(), " J, ", m.step_count, " steps");
  MESSAGE("tumbling block: turned ", turned * 180.0 / std::numbers::pi,
          " deg, came to rest at x = ", end.x(), " m (toe at ", toe.x(), " m), kinetic ",
          m.kinetic_energy(), " J of ", released, " J released; worst gain ",
          worst_gain / budget.scale(), " of the scale; ", m.step_count, " steps");
  CHECK(std::abs(turned) > 2.0 * std::numbers::pi);  // it tumbled, over and over
  CHECK(end.x() > toe.x());                          // down the slope, on the floor
  CHECK(end.y() > toe.y());
  CHECK(end.y() < toe.y() + 0.2);
  CHECK(m.kinetic_energy() < 1e-4 * released);  // at rest
  CHECK(worst_gain < 1e-3 * budget.scale());    // the landing made no energy
}
