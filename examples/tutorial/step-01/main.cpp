// Tutorial step 1: a particle sliding down a frictional slope.
//
// The smallest model with both kinds of body: one fixed block, a triangle whose long side is a
// slope of angle θ, and one particle placed on it at rest. With its rotation locked the particle
// cannot roll, so it slides, and Newton's law along the slope gives the closed form
//
//   s(t) = ½ g (sin θ − μ cos θ) t²,   μ = tan φ,
//
// which this program checks: it returns 0 when the simulated distance is within 0.5 % of it.
// The same case, with rotation, is the seed paper's Figs. 5–7 (examples/paper/sliding_particle).
#include <bpcm/bpcm.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>

// A model is composed at compile time from one policy per role (docs/architecture.md): the
// dimension, the finite element of the blocks, the law of the block material, the contact law
// of the particles and the way a failed element becomes particles. None of these choices costs a
// run-time dispatch. The block here never fails, so a linear elastic law is enough.
struct slope_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};

int main() {
  const double theta = 30.0 * std::numbers::pi / 180.0, phi_deg = 20.0, g = 9.81;
  const double radius = 0.1, duration = 0.5;

  bpcm::model<slope_config> m;

  // The block: the triangle (0,0), (L,0), (0,H), counter-clockwise (docs/conventions.md); its
  // hypotenuse falls from (0,H) at the angle θ. A mesh is just nodes and cells, so one cell is a
  // valid block. Contact material 1 names the block's row of the contact table.
  const double length = 3.0, L = length * std::cos(theta), H = length * std::sin(theta);
  bpcm::simplex_mesh<2> triangle;
  triangle.nodes = {{0.0, 0.0}, {L, 0.0}, {0.0, H}};
  triangle.cells = {{0, 1, 2}};
  const bpcm::linear_elastic::params rock{bpcm::elastic_moduli::from_young_poisson(30e9, 0.25)};
  const bpcm::index slope = m.add_block(triangle, {2500.0, rock}, /*contact material*/ 1);
  m.fix_body(slope);  // every node of the block is held: a rigid slope

  // The particle: touching the slope (zero overlap) half a metre below its top, material 0.
  const bpcm::vec<2> down(std::cos(theta), -std::sin(theta)),
      normal(std::sin(theta), std::cos(theta));
  const bpcm::vec<2> top(0.0, H);
  const bpcm::index p = m.add_particle(top + 0.5 * down + radius * normal, radius, 2500.0, 0);
  m.settings.lock_rotation = true;  // translation only: it slides, it cannot roll

  // The contact law between particle material 0 and block material 1: brittle Mohr–Coulomb
  // (seed paper Eqs. 15–21), here without bond strength, so only its friction limit acts,
  // |F_s| ≤ μ F_n (Eq. 20). The particle's moduli set the normal and shear springs of a
  // particle–block contact (Eqs. 27–28).
  bpcm::contact_material stone;
  stone.young = 30e9;
  stone.friction_deg = phi_deg;
  m.set_contact(0, 1, bpcm::brittle_mohr_coulomb::particle_block(stone, stone));
  m.set_gravity({0.0, -g});

  // Explicit time integration is stable only below a critical step: the model estimates it from
  // the elements and from every contact spring (docs/theory.md §2.3) and keeps it up to date.
  m.use_stable_time_step();

  // A particle placed with zero overlap would first sink into its contact and ring. settle()
  // steps with local damping until the normal spring carries the weight, then zeroes every
  // velocity and leaves the clock at t = 0; the distance is measured from the settled position.
  m.settle(0.02);
  const bpcm::vec<2> x0 = m.particles.x[p];

  // run_until steps to t = duration; observers (none here) would be called after every step.
  m.run_until(duration);

  const double s = (m.particles.x[p] - x0).dot(down);
  const double mu = std::tan(phi_deg * std::numbers::pi / 180.0);
  const double exact = 0.5 * g * (std::sin(theta) - mu * std::cos(theta)) * duration * duration;
  const double error = std::abs(s - exact) / exact;
  std::printf("step-01: %lld steps of %.3g s; s = %.6f m, closed form %.6f m, error %.2e\n",
              m.step_count, m.time_step(), s, exact, error);
  return error < 5e-3 ? 0 : 1;
}
