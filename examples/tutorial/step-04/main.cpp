// Tutorial step 4: a block fails and becomes particles.
//
// The point of the block–particle coupled model: a block is a continuum until its material has
// failed, and then it is a granular medium. The block law here is strain-softening Mohr–Coulomb
// with a tension cutoff (seed paper Eqs. 12–14): past the tensile strength σt the element yields,
// and its strength softens linearly with the plastic strain to zero (Eq. 14). At the end of every
// step, an element whose tensile strength or cohesion has reached zero is deleted and particles
// take its place (§3.3): a random cluster of N particles with radii by Eq. 22 and masses by
// Eq. 23, the element's velocity field at their centres (Eq. 29), and first contacts that start
// from the element's stress (Eq. 30).
//
// A free bar is stretched by an initial velocity field pointing away from its centre. Nothing
// outside acts on it (no gravity, no supports), so whatever breaks:
//  * the mass is the same to round-off, and each cluster weighs what its element did (Eq. 23);
//  * the momentum stays zero (every contact and element force acts in equal and opposite pairs,
//    and Eq. 29 hands the element's momentum over to its particles);
//  * each replaced element made exactly N particles.
#include <bpcm/bpcm.hpp>
#include <cmath>
#include <cstdio>

struct failing_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::mohr_coulomb_softening;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::random_cluster;
};

int main() {
  const double rho = 2500.0, young = 1e8, rate = 1.0;  // stretching rate ε̇ (1/s)

  bpcm::model<failing_config> m(/*seed of the clusters' random radii and positions*/ 7);
  m.generation_params.count = 10;  // N (the paper uses 100; 10 keeps this quick)

  // The rock: weak in tension (σt = 50 kPa, reached at a strain of about 5e-4) and brittle
  // (σt softens to zero over a tensile plastic strain of 1e-3).
  bpcm::mohr_coulomb_softening::properties rock;
  rock.elastic = bpcm::elastic_moduli::from_young_poisson(young, 0.25);
  rock.cohesion = 2e5;
  rock.tension = 5e4;
  rock.friction_deg = 30.0;
  rock.ultimate_tensile_strain = 1e-3;
  const auto bar = bpcm::structured_rectangle({-1.0, -0.25}, {1.0, 0.25}, 8, 2);
  m.add_block(bar, {rho, bpcm::mohr_coulomb_softening::params(rock)}, 0);

  // The particles of a failed element take the block's contact material, 0. Their contact
  // parameters (for particle pairs and particles on the remaining block) come from the table.
  bpcm::contact_material c;
  c.young = young;
  c.friction_deg = 30.0;
  c.tensile = rock.tension;
  c.cohesion = rock.cohesion;
  m.set_contact(0, 0, bpcm::brittle_mohr_coulomb::from(c));

  // v = ε̇ (x, 0): the bar is pulled apart symmetrically, so its momentum is zero.
  for (bpcm::index n = 0; n < m.blocks.nodes.size(); ++n)
    m.blocks.nodes.v[n] = {rate * m.blocks.nodes.x[n].x(), 0.0};
  const double mass0 = m.total_mass();
  double momentum_scale = 0.0;  // Σ m |v|, what the momentum is judged against
  for (bpcm::index n = 0; n < m.blocks.nodes.size(); ++n)
    momentum_scale += m.blocks.nodes.m[n] * m.blocks.nodes.v[n].norm();

  // The model re-estimates the stable step after each replacement: small particles on stiff
  // contacts need a shorter one than the elements did.
  m.use_stable_time_step();
  const double dt0 = m.time_step();
  m.run_until(0.01);

  // Eq. 23, element by element: the cluster of each record weighs ρ V0 of its element.
  const auto& elements = m.blocks.elements;
  double worst_share = 0.0;
  long long made = 0;
  bool counts_ok = true;
  for (const bpcm::replacement_record& r : m.replacements) {
    double cluster = 0.0;
    for (bpcm::index i = r.first_particle; i < r.first_particle + r.particle_count; ++i)
      cluster += m.particles.m[i];
    const double element_mass = rho * elements.volume0[r.element];
    worst_share = std::max(worst_share, std::abs(cluster - element_mass) / element_mass);
    counts_ok = counts_ok && r.particle_count == m.generation_params.count;
    made += r.particle_count;
  }
  const double mass_error = std::abs(m.total_mass() - mass0) / mass0;
  const double momentum = m.momentum().norm() / momentum_scale;
  std::printf(
      "step-04: %zu of %lld elements replaced by %lld particles; time step %.3g -> %.3g s; "
      "mass error %.1e (worst cluster %.1e), momentum %.1e of sum m|v|\n",
      m.replacements.size(), static_cast<long long>(elements.size()), made, dt0, m.time_step(),
      mass_error, worst_share, momentum);
  const bool ok = !m.replacements.empty() && counts_ok && made == m.particles.size() &&
                  mass_error < 1e-12 && worst_share < 1e-12 && momentum < 1e-12;
  return ok ? 0 : 1;
}
