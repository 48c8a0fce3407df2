// Restitution as a contact property in the coupled model (law/restitution.hpp, docs/theory.md
// §3.5), in the style of Chung & Ooi (2011) test 3, a normal impact on a linear spring without
// gravity: a particle on a fixed block (m* = the particle's mass: a fixed node is an infinite
// mass) and on a free heavy block, and an FE block dropped on a fixed FE block through
// semi-springs (semi-edges too in 3D). The measured restitution, the normal relative velocity
// after the impact over the one before, must be the input e.
#include <doctest/doctest.h>

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/solve/model.hpp>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "model_config.hpp"

namespace restitution_test {

using namespace bpcm;
using config_2 = bpcm::test::model_config<2, linear_elastic>;
using config_3 = bpcm::test::model_config<3, linear_elastic>;
template <int D>
using rig = model<std::conditional_t<D == 2, config_2, config_3>>;

/// The mass-weighted velocity of a body's nodes (its centroid velocity).
template <int D>
vec<D> body_velocity(const rig<D>& m, bpcm::index body) {
  const auto& b = m.blocks.bodies[static_cast<std::size_t>(body)];
  vec<D> p = vec<D>::Zero();
  double mass = 0.0;
  for (bpcm::index n = b.first_node; n < b.first_node + b.node_count; ++n) {
    p += m.blocks.nodes.m[n] * m.blocks.nodes.v[n];
    mass += m.blocks.nodes.m[n];
  }
  return (p / mass).eval();
}

/// Steps until `touching()` has been true and is false again (the impact is over).
template <int D, class Touching>
void until_separated(rig<D>& m, Touching&& touching, long max_steps = 200000) {
  bool touched = false;
  for (long s = 0; s < max_steps; ++s) {
    m.step();
    if (touching()) {
      touched = true;
    } else if (touched) {
      return;
    }
  }
  FAIL("the impact did not end in ", max_steps, " steps");
}

template <int D>
simplex_mesh<D> slab(double half_width, double bottom, double top, int cells) {
  if constexpr (D == 2) {
    return structured_rectangle({-half_width, bottom}, {half_width, top}, cells, 1);
  } else {
    return structured_box({-half_width, -half_width, bottom}, {half_width, half_width, top}, cells,
                          cells, 1);
  }
}

/// A particle (R = 0.05 m, ρ = 250, E = 1e6 Pa) falling at 0.1 m/s on the top face of a 2 m wide
/// block, fixed or free. Returns the measured restitution with respect to the block's centroid.
/// The fixed block is light (ρ = 5: its top nodes weigh about as much as the particle), so that
/// a reduced mass taken from its fixed nodes would miss e by far; the free block (ρ = 2500,
/// E = 1e10 Pa) is heavy and stiff against the particle, so that the particle sees it as rigid.
template <int D>
double particle_on_block(double e, bool fixed) {
  rig<D> m;
  m.settings.replacement = false;
  const block_material<linear_elastic> block{
      fixed ? 5.0 : 2500.0,
      linear_elastic::params{elastic_moduli::from_young_poisson(fixed ? 1e8 : 1e10, 0.25)}};
  const bpcm::index body = m.add_block(slab<D>(1.0, -1.0, 0.0, 1), block, 1);
  if (fixed) m.fix_body(body);
  const double r = 0.05;
  vec<D> x = vec<D>::Zero();
  x[D - 1] = r + 1e-7;
  x[0] = 0.1;  // away from the internal diagonal of the top face
  if constexpr (D == 3) x[1] = 0.3;
  const bpcm::index p = m.add_particle(x, r, 250.0, 0);
  m.particles.v[p][D - 1] = -0.1;
  contact_material grain, rock;
  grain.young = 1e6;
  grain.friction_deg = rock.friction_deg = 30.0;
  grain.restitution = e;
  rock.young = 1e10;  // rock keeps e = 1: the pair takes the smaller e, the grain's
  m.set_contact(0, 1, brittle_mohr_coulomb::particle_block(grain, rock));
  // Eqs. 27–28: K_n = E A_c/R, A_c = 2R (2D), πR² (3D); the undamped duration sets the step.
  const double kn = grain.young * (D == 2 ? 2.0 * r : std::numbers::pi * r * r) / r;
  const double tc = std::numbers::pi * std::sqrt(m.particles.m[p] / kn);
  m.set_time_step(tc / 200.0);
  const double before = m.particles.v[p][D - 1] - body_velocity<D>(m, body)[D - 1];
  until_separated<D>(m, [&] { return !m.contacts().empty(); });
  const double after = m.particles.v[p][D - 1] - body_velocity<D>(m, body)[D - 1];
  return -after / before;
}

/// A block of E = 1e10 Pa dropped at 0.1 m/s (no gravity) flat on a fixed wider bed through
/// semi-springs of penalty κ = 1e-3, so that the contact springs are far softer than the block
/// (which then moves as a rigid body: no elastic vibration enters the rebound). Returns the
/// measured restitution of the block's centroid velocity.
template <int D>
double block_on_block(double e) {
  rig<D> m;
  m.settings.replacement = false;
  m.settings.block_penalty = 1e-3;
  const block_material<linear_elastic> stiff{
      2500.0, linear_elastic::params{elastic_moduli::from_young_poisson(1e10, 0.25)}};
  const bpcm::index bed = m.add_block(slab<D>(1.0, -0.5, 0.0, 2), stiff, 0);
  const bpcm::index top = m.add_block(slab<D>(0.25, 1e-7, 0.5 + 1e-7, 1), stiff, 1);
  m.fix_body(bed);
  const auto& b = m.blocks.bodies[static_cast<std::size_t>(top)];
  for (bpcm::index n = b.first_node; n < b.first_node + b.node_count; ++n)
    m.blocks.nodes.v[n][D - 1] = -0.1;
  contact_material joint;
  joint.young = 1e10;
  joint.friction_deg = 30.0;
  joint.restitution = e;
  const auto p = brittle_mohr_coulomb::from(joint);
  m.set_contact(0, 0, p);
  m.set_contact(0, 1, p);
  m.set_contact(1, 1, p);
  m.use_stable_time_step();
  const double before = body_velocity<D>(m, top)[D - 1];
  until_separated<D>(m, [&] { return !m.block_contacts().empty(); });
  return -body_velocity<D>(m, top)[D - 1] / before;
}

template <int D>
double magnitude(const angular<D>& a) {
  if constexpr (D == 2) {
    return std::abs(a);
  } else {
    return a.norm();
  }
}

/// A spinning particle (μ_r = `rolling`) strikes a free block obliquely, no gravity. Returns the
/// change of the total angular momentum over the impact, and in `spin` the particle's final
/// spin angular momentum I ω.
template <int D>
double rolling_impact(double rolling, angular<D>& spin) {
  rig<D> m;
  m.settings.replacement = false;
  const block_material<linear_elastic> block{
      2500.0, linear_elastic::params{elastic_moduli::from_young_poisson(1e9, 0.25)}};
  m.add_block(slab<D>(0.5, -0.2, 0.0, 2), block, 1);
  const double r = 0.05;
  vec<D> x = vec<D>::Zero();
  x[D - 1] = r + 1e-7;
  x[0] = 0.13;
  if constexpr (D == 3) x[1] = 0.21;
  const bpcm::index p = m.add_particle(x, r, 2500.0, 0);
  m.particles.v[p][D - 1] = -0.2;
  m.particles.v[p][0] = 0.05;
  if constexpr (D == 2) {
    m.particles.w[p] = 30.0;
  } else {
    m.particles.w[p] = vec<3>(10.0, 30.0, 0.0);
  }
  contact_material grain;
  grain.young = 1e7;
  grain.friction_deg = 30.0;
  grain.rolling_friction = rolling;
  m.set_contact(0, 1, brittle_mohr_coulomb::particle_block(grain, grain));
  const double kn = grain.young * dimension<D>::contact_area(r) / r;
  m.set_time_step(std::numbers::pi * std::sqrt(m.particles.m[p] / kn) / 100.0);
  const angular<D> before = bpcm::test::angular_momentum(m);
  until_separated<D>(m, [&] { return !m.contacts().empty(); });
  spin = m.particles.inertia[p] * m.particles.w[p];
  const angular<D> change = bpcm::test::angular_momentum(m) - before;
  return magnitude<D>(change);
}

}  // namespace restitution_test

TEST_CASE("a particle rebounds from a fixed and from a free block with the contact e within 1 %") {
  using namespace restitution_test;
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    CAPTURE(e);
    const double f2 = particle_on_block<2>(e, true), f3 = particle_on_block<3>(e, true);
    const double m2 = particle_on_block<2>(e, false), m3 = particle_on_block<3>(e, false);
    MESSAGE("input e ", e, ": fixed block 2D ", f2, ", 3D ", f3, "; free block 2D ", m2, ", 3D ",
            m3);
    CHECK(std::abs(f2 - e) < 1e-2 * e);
    CHECK(std::abs(f3 - e) < 1e-2 * e);
    CHECK(std::abs(m2 - e) < 1e-2 * e);
    CHECK(std::abs(m3 - e) < 1e-2 * e);
  }
}

TEST_CASE(
    "an FE block dropped on a fixed FE block rebounds with the contact e within 1 %, 2D and 3D") {
  using namespace restitution_test;
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    CAPTURE(e);
    const double b2 = block_on_block<2>(e), b3 = block_on_block<3>(e);
    MESSAGE("input e ", e, ": tri3 2D ", b2, ", tet4 3D ", b3);
    CHECK(std::abs(b2 - e) < 1e-2 * e);
    CHECK(std::abs(b3 - e) < 1e-2 * e);
  }
}

TEST_CASE("a rolling couple between a particle and a free block keeps the angular momentum") {
  using namespace restitution_test;
  const auto check = [](auto dim) {
    constexpr int D = decltype(dim)::value;
    angular<D> with = dimension<D>::zero_angular(), without = with;
    const double drift = rolling_impact<D>(0.3, with);
    rolling_impact<D>(0.0, without);
    // What the couple changed of the particle's spin: without its reaction on the block's facet
    // nodes the total would change by as much.
    const angular<D> difference = with - without;
    const double couple = magnitude<D>(difference);
    MESSAGE(D, "D: the couple changed the spin by ", couple, " N·m·s, the total by ", drift);
    CHECK(couple > 1e-3 * magnitude<D>(without));
    CHECK(drift < 1e-9 * couple);
  };
  check(std::integral_constant<int, 2>{});
  check(std::integral_constant<int, 3>{});
}
