// The variable-step central difference (solve/model.hpp, step_with): when Δt changes, the
// increments of the motion just made (element strains, contact springs) take the step that made
// it, and the kick v^{n+½} = v^{n−½} + ½(Δt_old + Δt_new) a^n the mean of the two. A run whose
// step changes part-way is then second-order accurate like a constant-step run: halving both
// steps divides their difference by about 4 (with the new Δt for everything, by about 2).
#include <doctest/doctest.h>

#include "../model_config.hpp"

#include <algorithm>
#include <bpcm/mesh/structured.hpp>
#include <cmath>

using namespace bpcm;

namespace step_change {
using config = test::model_config<2, linear_elastic, single_particle>;

/// A free elastic block spinning and stretching, and beside it two bonded discs moving apart:
/// the element stresses and the bond spring carry the motion, with no contact opening or closing.
void build(model<config>& m) {
  const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e8, 0.25)};
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 0.5), 4, 2), {2000.0, ep}, 0);
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e12;
  c.cohesion = 1e12;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    const vec<2> r = m.blocks.nodes.x[i] - vec<2>(0.5, 0.25);
    m.blocks.nodes.v[i] = vec<2>(0.3 * r.x() - 2.0 * r.y(), 2.0 * r.x() + 0.1 * r.y());
  }
  const bpcm::index a = m.add_particle(vec<2>(3.0, 0.0), 0.1, 2000.0, 0);
  const bpcm::index b = m.add_particle(vec<2>(3.2, 0.0), 0.1, 2000.0, 0);
  m.bond(a, b);
  m.particles.v[a] = vec<2>(-0.2, 0.05);
  m.particles.v[b] = vec<2>(0.2, 0.0);
  m.particles.w[a] = 3.0;
}

/// Node and particle positions after `steps` steps of dt, or, with `change`, steps/2 of dt and
/// then 2·(steps/2) of dt/2 (the same end time).
std::vector<vec<2>> run(double dt, int steps, bool change) {
  model<config> m;
  build(m);
  m.set_time_step(dt);
  if (!change) {
    for (int s = 0; s < steps; ++s) m.step();
  } else {
    for (int s = 0; s < steps / 2; ++s) m.step();
    m.set_time_step(0.5 * dt);
    for (int s = 0; s < steps; ++s) m.step();
  }
  std::vector<vec<2>> x = m.blocks.nodes.x;
  x.insert(x.end(), m.particles.x.begin(), m.particles.x.end());
  return x;
}

double largest_difference(const std::vector<vec<2>>& a, const std::vector<vec<2>>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}
}  // namespace step_change

TEST_CASE("a run whose time step changes part-way is second-order accurate") {
  model<step_change::config> probe;
  step_change::build(probe);
  const double dt = 0.25 * probe.critical_time_step();
  const int steps = 400;
  const double coarse = step_change::largest_difference(step_change::run(dt, steps, false),
                                                        step_change::run(dt, steps, true));
  const double fine = step_change::largest_difference(step_change::run(0.5 * dt, 2 * steps, false),
                                                      step_change::run(0.5 * dt, 2 * steps, true));
  const double finer = step_change::largest_difference(
      step_change::run(0.25 * dt, 4 * steps, false), step_change::run(0.25 * dt, 4 * steps, true));
  MESSAGE("step change against constant step: ", coarse, " m at dt = ", dt, " s, ", fine,
          " m at dt/2, ", finer, " m at dt/4: ratios ", coarse / fine, ", ", fine / finer);
  // Second order: about 4 per halving (two second-order runs with different error constants:
  // 5.7 and 3.6 measured), 16 over two. With the new step for the old motion the difference
  // was 4.7 times larger at dt and fell 2.7 times at the first halving (first order: 2).
  CHECK(coarse > 0.0);
  CHECK(coarse / fine > 3.0);
  CHECK(fine / finer > 3.0);
  CHECK(coarse / finer > 10.0);
}
