// Multi-rate stepping (model_settings::node_substeps, docs/conventions.md "Multi-rate stepping"):
// a stiff elastic block takes n substeps per step of the soft particles that hold it up and
// strike it. What must hold whatever n is: the energy budget closes (no force does work that the
// budget does not see, and the held particle–block forces do the same work on both sides),
// momentum is exchanged exactly, and the motion converges to that of one rate as the step shrinks.
#include <doctest/doctest.h>

#include "../model_config.hpp"

#include <bpcm/io/checkpoint.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/energy_budget.hpp>
#include <cmath>
#include <vector>

using namespace bpcm;

namespace multi_rate_test {
using struck_config = test::model_config<2, linear_elastic, single_particle>;
using struck_model = model<struck_config>;

/// A granite-like block (E = 10 GPa, 24 elements) on a tray of fixed discs, and five free discs
/// falling onto it at 2 m/s; the discs' contacts are 1000× softer than the rock, so the block's
/// elements allow a step about 60× shorter than the particles' springs.
void build_struck_block(struck_model& m, bool gravity = true, bool fixed_row = true) {
  const linear_elastic::params rock{elastic_moduli::from_young_poisson(1e10, 0.25)};
  m.add_block(structured_rectangle(vec<2>(-0.5, 0.1), vec<2>(0.5, 0.4), 4, 3), {2500.0, rock}, 0);
  contact_material c;
  c.young = 1e7;
  c.poisson = 0.25;
  c.friction_deg = 20;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  if (fixed_row) {
    // A tray of fixed discs: a floor under the block and its sides, and two walls that keep the
    // discs which slide off the block on the floor.
    for (int i = 0; i < 21; ++i) {
      const bpcm::index p = m.add_particle(vec<2>(-1.0 + 0.1 * i, 0.05), 0.05, 2500.0, 0);
      m.particles.prescribe(p, vec<2>::Zero());
    }
    for (int j = 1; j < 5; ++j)
      for (double side : {-1.0, 1.0}) {
        const bpcm::index p = m.add_particle(vec<2>(side, 0.05 + 0.1 * j), 0.05, 2500.0, 0);
        m.particles.prescribe(p, vec<2>::Zero());
      }
  }
  for (int i = 0; i < 5; ++i) {
    const bpcm::index p = m.add_particle(vec<2>(-0.3 + 0.15 * i, 0.47 + 0.01 * i), 0.05, 2500.0, 0);
    m.particles.v[p] = vec<2>(0.1 * (i - 2), -2.0);
  }
  if (gravity) m.set_gravity(vec<2>(0, -9.81));
}

vec<2> linear_momentum(const struck_model& m) {
  vec<2> p = vec<2>::Zero();
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i)
    p += m.blocks.nodes.m[i] * m.blocks.nodes.v[i];
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    if (!m.particles.fixed[i]) p += m.particles.m[i] * m.particles.v[i];
  return p;
}

/// The positions of every free particle and block node.
std::vector<double> positions(const struck_model& m) {
  std::vector<double> x;
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i)
    x.insert(x.end(), {m.blocks.nodes.x[i][0], m.blocks.nodes.x[i][1]});
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    x.insert(x.end(), {m.particles.x[i][0], m.particles.x[i][1]});
  return x;
}

double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}
}  // namespace multi_rate_test

TEST_CASE("multi-rate: the rates of the struck block and the split chosen from them") {
  using namespace multi_rate_test;
  struck_model single;
  build_struck_block(single);
  const time_step_report one = single.step_report();
  CHECK(one.substeps == 1);
  CHECK(one.governing == step_class::block_elements);
  // The particles' springs allow a much longer step than the rock's elements.
  const double ratio = one.particle_rate_step / one.block_rate_step;
  CHECK(ratio > 5.0);
  CHECK(one.time_step == doctest::Approx(one.block_rate_step).epsilon(1e-12));

  struck_model chosen;
  build_struck_block(chosen);
  chosen.settings.node_substeps = 0;
  const time_step_report r = chosen.step_report();
  // n = ⌈particle rate / block rate⌉: the particles step at their own limit, the nodes within
  // theirs.
  CHECK(r.substeps == static_cast<int>(std::ceil(ratio)));
  CHECK(r.time_step == doctest::Approx(r.particle_rate_step).epsilon(1e-12));
  CHECK(r.node_step <= r.block_rate_step * (1 + 1e-12));
  CHECK(r.node_step * r.substeps == doctest::Approx(r.time_step).epsilon(1e-12));
  CHECK(r.governing != step_class::block_elements);
  CHECK(r.to_string().find("multi-rate: block nodes take") != std::string::npos);

  struck_model fixed;
  build_struck_block(fixed);
  fixed.settings.node_substeps = 4;
  const time_step_report f = fixed.step_report();
  CHECK(f.substeps == 4);
  CHECK(f.time_step == doctest::Approx(4.0 * f.block_rate_step).epsilon(1e-12));

  SUBCASE("where the particles set the step, the automatic split is one rate, bit for bit") {
    // Soft rock: the elements allow more than the particles' springs.
    auto soft_scene = [](struck_model& m) {
      const linear_elastic::params soft{elastic_moduli::from_young_poisson(1e6, 0.25)};
      m.add_block(structured_rectangle(vec<2>(-0.5, 0.1), vec<2>(0.5, 0.4), 4, 3), {2500.0, soft},
                  0);
      contact_material c;
      c.young = 1e8;
      c.poisson = 0.25;
      c.friction_deg = 20;
      m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
      for (int i = 0; i < 5; ++i) m.add_particle(vec<2>(-0.3 + 0.15 * i, 0.449), 0.05, 2500.0, 0);
      m.set_gravity(vec<2>(0, -9.81));
    };
    struck_model a, b;
    soft_scene(a);
    soft_scene(b);
    b.settings.node_substeps = 0;
    CHECK(b.step_report().substeps == 1);
    for (int s = 0; s < 300; ++s) a.step(), b.step();
    CHECK(positions(a) == positions(b));
  }
}

TEST_CASE("multi-rate: the momentum the discs give the free block comes back to the discs") {
  using namespace multi_rate_test;
  for (int n : {4, 16}) {
    CAPTURE(n);
    struck_model m;
    build_struck_block(m, /*gravity=*/false, /*fixed_row=*/false);
    m.settings.node_substeps = n;
    m.use_stable_time_step();
    const vec<2> p0 = linear_momentum(m);
    // The discs strike the block in space and rebound; by then every contact has ended.
    m.run_until(0.08);
    REQUIRE(m.contacts().empty());
    CHECK(m.last_step_substeps() == n);
    double exchanged = 0.0;
    for (bpcm::index i = 0; i < m.particles.size(); ++i)
      exchanged += m.particles.m[i] * (m.particles.v[i] - vec<2>(0.1 * (i - 2), -2.0)).norm();
    REQUIRE(exchanged > 0.5 * p0.norm());
    // The discs took their impulses at the steps' instants, the nodes over their substeps; the
    // difference went back to the discs one step later, so the exchange is exact.
    const double defect = (linear_momentum(m) - p0).norm();
    MESSAGE("n=", n, " defect=", defect, " exchanged=", exchanged);
    CHECK(defect < 1e-12 * exchanged);
  }
}

TEST_CASE("multi-rate: the energy budget of the undamped struck block closes over 1e5 steps" *
          doctest::test_suite("release_only")) {
  using namespace multi_rate_test;
  for (int n : {1, 4, 16}) {
    CAPTURE(n);
    struck_model m;
    build_struck_block(m);
    m.settings.node_substeps = n;
    m.use_stable_time_step();
    energy_budget<2> budget(0);
    double worst = 0.0, least_taken = 0.0;
    for (int s = 0; s < 100000; ++s) {
      m.step_with(m.blocks.damping, budget);
      budget(m);
      worst = std::max(worst, std::abs(budget.current().residual));
      least_taken = std::min(least_taken, -budget.current().work_contacts);
    }
    CHECK(m.last_step_substeps() == n);
    CAPTURE(worst);
    CAPTURE(budget.scale());
    // The discs fell, struck and came to rest on the block, which rang: the kinetic energy of the
    // impacts went into contacts (friction) and the block's strain.
    REQUIRE(budget.scale() > 10.0);
    MESSAGE("n=", n, " worst=", worst, " scale=", budget.scale(), " least=", least_taken);
    CHECK(worst <= 1e-3 * budget.scale());
    // The contacts took energy (stored and dissipated); they never gave back more than they
    // took, but for a transient at the impact at n > 1 (a disc feels the force of the step's
    // start while its spring follows the block's substeps): 0.44 J of 526 J at n = 16.
    CHECK(least_taken >= -2e-3 * budget.scale());
  }
}

TEST_CASE("multi-rate: the motion converges to the single-rate motion as the step shrinks") {
  using namespace multi_rate_test;
  // The reference: one rate at a quarter of the block's stable step.
  struck_model ref;
  build_struck_block(ref);
  const double block_rate = ref.step_report().block_rate_step;
  const double t_end = 0.06;  // the discs strike the block at about 0.01 s
  const auto run = [t_end](struck_model& m, double step) {
    const auto steps = static_cast<long long>(std::ceil(t_end / step));
    m.set_time_step(t_end / static_cast<double>(steps), /*force=*/true);
    for (long long s = 0; s < steps; ++s) m.step();
  };
  run(ref, 0.25 * block_rate);
  const std::vector<double> x_ref = positions(ref);
  std::vector<double> error;
  for (double refine : {1.0, 0.5, 0.25}) {
    struck_model m;
    build_struck_block(m);
    m.settings.node_substeps = 8;
    run(m, 8.0 * block_rate * refine);
    REQUIRE(m.last_step_substeps() == 8);
    error.push_back(largest_difference(positions(m), x_ref));
  }
  CAPTURE(error[0]);
  CAPTURE(error[1]);
  CAPTURE(error[2]);
  MESSAGE("errors ", error[0], " ", error[1], " ", error[2]);
  CHECK(error[0] > 0.0);
  CHECK(error[1] < 0.6 * error[0]);
  CHECK(error[2] < 0.6 * error[1]);
}

TEST_CASE("multi-rate: a checkpoint written between two steps continues bit for bit") {
  using namespace multi_rate_test;
  struck_model a;
  build_struck_block(a);
  a.settings.node_substeps = 0;
  a.use_stable_time_step();
  REQUIRE(a.node_substeps() > 1);
  // Past the impact, so that the momentum windows hold something.
  for (int s = 0; s < 300; ++s) a.step();
  const std::vector<unsigned char> bytes = checkpoint_bytes(a);
  const int substeps = a.node_substeps();
  for (int s = 0; s < 300; ++s) a.step();
  struck_model b;
  restore_checkpoint(b, bytes, "multi-rate checkpoint");
  CHECK(b.node_substeps() == substeps);
  for (int s = 0; s < 300; ++s) b.step();
  CHECK(positions(b) == positions(a));
  CHECK(linear_momentum(b) == linear_momentum(a));
}
