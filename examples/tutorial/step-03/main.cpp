// Tutorial step 3: a particle bounces on a block.
//
// Step 1 had a particle resting on a block; here one falls onto it. A particle–block contact
// exists while the particle overlaps a free facet of a block (one contact per particle and cell,
// on the closest feature: docs/conventions.md). Its normal force is a linear spring (seed paper
// Eqs. 17, 27–28) with a dashpot whose damping ratio ζ gives the coefficient of restitution e of
// the contact material (law/restitution.hpp, docs/theory.md §3.5):
//
//   v_out = e v_in,   and so the rebound height h_1 = e² h_0.
//
// The program drops a particle from h_0, records the impact and rebound speeds and the top of
// the rebound, and checks both ratios against e (1 %).
#include <algorithm>
#include <bpcm/bpcm.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>

struct drop_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};

int main() {
  const double e = 0.5, drop = 0.2, radius = 0.05, g = 9.81;

  bpcm::model<drop_config> m;
  // A slab of 8 × 1 rectangles as the floor, fixed; its top is y = 0.
  const auto slab = bpcm::structured_rectangle({-0.4, -0.1}, {0.4, 0.0}, 8, 1);
  const bpcm::linear_elastic::params rock{bpcm::elastic_moduli::from_young_poisson(1e9, 0.25)};
  m.fix_body(m.add_block(slab, {2500.0, rock}, 1));
  // The particle starts with its lowest point `drop` above the slab, off the mesh's nodes.
  const bpcm::index p = m.add_particle({0.013, drop + radius}, radius, 2500.0, 0);
  m.settings.lock_rotation = true;

  bpcm::contact_material stone;
  stone.young = 1e9;
  stone.friction_deg = 30.0;
  stone.restitution = e;  // a pair of materials takes the smaller e; the slab's is 1 (none)
  bpcm::contact_material floor = stone;
  floor.restitution = 1.0;
  m.set_contact(0, 1, bpcm::brittle_mohr_coulomb::particle_block(stone, floor));
  m.set_gravity({0.0, -g});

  // The time step. The model's estimate (use_stable_time_step) sees the contacts that exist
  // when it is taken, and before the impact there are none: it would step by the slab's element
  // limit, a sixth of the contact's duration, and resolve the impact too coarsely to give e to
  // 1 %. So the step is set by hand to a hundredth of the contact duration t_c = π √(m / k_n)
  // (k_n = E A_c / R with A_c = 2R per metre, Eqs. 27–28).
  const double mass = m.particles.m[p], k_n = stone.young * 2.0 * radius / radius;
  const double t_c = std::numbers::pi * std::sqrt(mass / k_n);
  m.set_time_step(t_c / 100.0);

  // An observer is any callable `obs(model)`; run_until calls it after every step. This one
  // watches the contact list: the speed on the last step before the first contact is the impact
  // speed, the speed on the first step after it ends the rebound speed; then it records the
  // highest point of the particle's bottom.
  double v_in = 0.0, v_out = 0.0, peak = -1.0;
  bool touched = false, left = false;
  auto watch = [&](const auto& model) {
    const double vy = model.particles.v[p].y();
    const bool touching = !model.contacts().empty();
    if (!touched && !touching) v_in = -vy;
    if (touching) touched = true;
    if (touched && !touching && !left) {
      left = true;
      v_out = vy;
    }
    if (left) peak = std::max(peak, model.particles.x[p].y() - radius);
  };
  // Free fall takes √(2h₀/g) = 0.20 s, the rebound rises for e v_in/g = 0.10 s.
  m.run_until(0.45, watch);

  const double v_exact = std::sqrt(2.0 * g * drop);
  const double velocity_ratio = v_out / v_in, height_ratio = peak / drop;
  std::printf(
      "step-03: %lld steps of %.3g s; impact %.4f m/s (free fall %.4f m/s), rebound %.4f m/s: "
      "v_out/v_in = %.4f (e = %.2f), h1/h0 = %.4f (e^2 = %.4f)\n",
      m.step_count, m.time_step(), v_in, v_exact, v_out, velocity_ratio, e, height_ratio, e * e);
  const bool ok = left && std::abs(v_in - v_exact) < 1e-2 * v_exact &&
                  std::abs(velocity_ratio - e) < 1e-2 * e &&
                  std::abs(height_ratio - e * e) < 1e-2 * e * e;
  return ok ? 0 : 1;
}
