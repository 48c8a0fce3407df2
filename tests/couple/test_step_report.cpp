// The time-step report (core/time_step.hpp, model::step_report): which entity sets the stable
// step, and each class's own limit, against the closed forms of the bound for one spring
// (Δt = 2/√λ, λ = (k_n + (1 + m r²/I) k_t)/m against a wall and k(1/m_i + 1/√(m_i m_j)) per
// spring between two particles), and the step taken the moment a block lands.
#include <doctest/doctest.h>

#include "../model_config.hpp"

#include <bpcm/mesh/structured.hpp>
#include <cmath>

using namespace bpcm;

namespace step_report_test {
using report_config = test::model_config<2, linear_elastic, single_particle>;

contact_material report_contact() {
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  return c;
}
const linear_elastic::params report_rock{elastic_moduli::from_young_poisson(1e8, 0.25)};
}  // namespace step_report_test

TEST_CASE("step report: the finest element of a block sets the step of a scene without contacts") {
  model<step_report_test::report_config> m;
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 2, 2),
              {2500.0, step_report_test::report_rock}, 0);
  const bpcm::index fine = m.add_block(structured_rectangle(vec<2>(3, 0), vec<2>(4, 1), 8, 8),
                                       {2500.0, step_report_test::report_rock}, 0);
  m.use_stable_time_step();
  const time_step_report& r = m.last_step_report();
  CHECK(r.governing == step_class::block_elements);
  CHECK(r.governing_entity.kind == step_entity::element);
  CHECK(r.governing_entity.body == fine);
  CHECK(r.elements.critical == doctest::Approx(m.blocks.critical_time_step()).epsilon(1e-14));
  CHECK(m.time_step() == doctest::Approx(m.settings.element_safety * r.elements.critical));
  // The fine body's elements are 4× smaller than the coarse one's and similar to them: the
  // stable step of a linear element scales with its size.
  model<step_report_test::report_config> coarse;
  coarse.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 2, 2),
                   {2500.0, step_report_test::report_rock}, 0);
  CHECK(coarse.step_report().elements.critical == doctest::Approx(4.0 * r.elements.critical));
  for (int c = 1; c < step_class_count; ++c) CHECK_FALSE(r.classes[c].bounded());
  CHECK(r.to_string().find("set by element") != std::string::npos);
}

TEST_CASE("step report: a particle resting on a block and two particles in contact") {
  SUBCASE("on a block: the particle-block class, 2/sqrt((k_n + k_t)/m) with rotation locked") {
    model<step_report_test::report_config> m;
    m.settings.lock_rotation = true;
    const bpcm::index bed = m.add_block(structured_rectangle(vec<2>(-1, -0.2), vec<2>(1, 0), 4, 1),
                                        {2500.0, step_report_test::report_rock}, 0);
    m.fix_body(bed);
    m.set_contact(0, 0, brittle_mohr_coulomb::from(step_report_test::report_contact()));
    const bpcm::index p = m.add_particle(vec<2>(0.1, 0.099), 0.1, 2500.0, 0);
    const time_step_report r = m.step_report();
    REQUIRE(m.contacts().size() == 1);
    const step_limit& pb = r.classes[static_cast<int>(step_class::particle_block_contacts)];
    REQUIRE(pb.bounded());
    CHECK(pb.kind == step_entity::particle);
    CHECK(pb.entity == p);
    // The law's springs of this very pair, in its own formula (brittle_mohr_coulomb.hpp).
    contact_kinematics<2> k;
    k.kind = contact_kind::particle_block;
    k.radius_2 = 0.1;
    k.reduced_mass = m.particles.m[p];
    const contact_stiffness s = brittle_mohr_coulomb::stiffness<2>(
        brittle_mohr_coulomb::from(step_report_test::report_contact()), k);
    CHECK(pb.critical ==
          doctest::Approx(2.0 / std::sqrt((s.normal + s.tangential) / m.particles.m[p])));
    CHECK(r.governing == step_class::particle_block_contacts);
    CHECK(r.governing_entity.entity == p);
    CHECK(r.time_step == doctest::Approx(std::min(m.settings.element_safety * r.elements.critical,
                                                  m.settings.contact_safety * pb.critical)));
  }
  SUBCASE("two particles: the lighter one sets the particle-contact class") {
    model<step_report_test::report_config> m;
    m.settings.lock_rotation = true;
    m.set_contact(0, 0, brittle_mohr_coulomb::from(step_report_test::report_contact()));
    const bpcm::index big = m.add_particle(vec<2>(0, 0), 0.2, 2500.0, 0);
    const bpcm::index small = m.add_particle(vec<2>(0.299, 0), 0.1, 2500.0, 0);
    const time_step_report r = m.step_report();
    REQUIRE(m.contacts().size() == 1);
    const step_limit& pp = r.classes[static_cast<int>(step_class::particle_contacts)];
    REQUIRE(pp.bounded());
    CHECK(pp.entity == small);
    contact_kinematics<2> k;
    k.kind = contact_kind::particle_particle;
    k.radius_1 = 0.2;
    k.radius_2 = 0.1;
    const double mi = m.particles.m[small], mj = m.particles.m[big];
    k.reduced_mass = mi * mj / (mi + mj);
    const contact_stiffness s = brittle_mohr_coulomb::stiffness<2>(
        brittle_mohr_coulomb::from(step_report_test::report_contact()), k);
    const double lambda = (s.normal + s.tangential) * (1.0 / mi + 1.0 / std::sqrt(mi * mj));
    CHECK(pp.critical == doctest::Approx(2.0 / std::sqrt(lambda)));
    // The pair's own masses: with the partner's mass taken as the lighter one's (the global
    // extreme) the bound would be smaller by √((1/mi + 1/mi)/(1/mi + 1/√(mi mj))).
    CHECK(pp.critical > 1.1 * 2.0 / std::sqrt((s.normal + s.tangential) * 2.0 / mi));
  }
}

TEST_CASE(
    "a block that lands takes the step of its new contacts at once, not at the next "
    "re-estimate") {
  model<step_report_test::report_config> m;
  m.settings.retime_interval = 1000000;  // no periodic re-estimate during the fall
  const bpcm::index bed = m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 0.2), 4, 1),
                                      {2500.0, step_report_test::report_rock}, 0);
  m.fix_body(bed);
  const bpcm::index block =
      m.add_block(structured_rectangle(vec<2>(0.2, 0.21), vec<2>(0.4, 0.41), 2, 2),
                  {2500.0, step_report_test::report_rock}, 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(step_report_test::report_contact()));
  m.set_gravity(vec<2>(0, -9.81));
  m.use_stable_time_step();
  const double in_flight = m.time_step();
  REQUIRE(m.last_step_report().governing == step_class::block_elements);
  int steps = 0;
  while (m.block_contacts().empty() && steps < 100000) m.step(), ++steps;
  REQUIRE_FALSE(m.block_contacts().empty());
  // The step just taken carried the first contact forces; it is within the springs' bound.
  const double landed = m.time_step();
  const time_step_report now = m.step_report();
  MESSAGE("in flight ", in_flight, " s, landed ", landed, " s, springs allow ", now.time_step,
          " s, after ", steps, " steps");
  CHECK(now.governing == step_class::block_springs);
  CHECK(now.governing_entity.body == block);
  CHECK(landed < in_flight);
  CHECK(landed <= now.time_step * 1.01);
  CHECK(m.last_step_report().governing == step_class::block_springs);
}
