// The energy budget through replacement of elements by particles (observe/energy_budget.hpp): the
// strain energy, mass and velocities an element hands to its particles are booked in the
// `replacement` column and the Eq. 30 preload in `preload`, so the balance closes through
// replacements and the energy accounted for never exceeds the initial mechanical energy.
#include <doctest/doctest.h>

#include "model_config.hpp"

#include <algorithm>
#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/energy_budget.hpp>
#include <bpcm/solve/model.hpp>
#include <cmath>
#include <fstream>
#include <string>

#include "scenes/bedding_scene.hpp"

using namespace bpcm;

namespace {
using elastic_2d = test::model_config<2, linear_elastic>;
}  // namespace

TEST_CASE("an elastic block losing elements to particles: the replacement is booked exactly") {
  // The vibrating, spinning block of test_energy_budget.cpp, with three elements replaced in
  // the middle of the run (at the end of a step, as model::step replaces): the replaced
  // elements carry strain and kinetic energy, and their particles' first contacts with the
  // block are preloaded by Eq. 30.
  model<elastic_2d> m;
  const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e7, 0.3)};
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 0.5), 6, 3), {2000.0, ep}, 0);
  contact_material c;
  c.young = 1e7;
  c.poisson = 0.3;
  c.friction_deg = 30;
  c.tensile = 1e4;
  c.cohesion = 1e4;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    const vec<2>& x = m.blocks.nodes.x[i];
    m.blocks.nodes.v[i] = vec<2>(0.2 * (x[0] - 0.5) - 0.3 * x[1], 0.3 * (x[0] - 0.5) + 0.2);
  }
  m.use_stable_time_step();
  energy_budget<2> budget(0);
  const double mass0 = m.total_mass();
  double worst = 0.0, jump = 0.0, last = 0.0, kinetic_change = 0.0;
  long long replaced_at = -1;
  // Called after each step and before the budget: to the budget, the replacement ends the step.
  // The kinetic energy the model has before and after is the independent measure of the
  // handover (single_particle: Eq. 29 velocity at the centroid and the nodes' spin).
  auto replace_some = [&](auto& model) {
    if (replaced_at >= 0 || model.time < 0.15) return;
    const double before = model.kinetic_energy();
    for (bpcm::index e : {8, 17, 27}) model.replace(e);
    kinetic_change = model.kinetic_energy() - before;
    replaced_at = model.step_count;
  };
  auto track = [&](const auto& model) {
    const double res = budget.current().residual;
    worst = std::max(worst, std::abs(res));
    if (model.step_count == replaced_at) jump = std::abs(res - last);
    last = res;
  };
  m.run_until(0.4, replace_some, budget, track);
  const energy_row& r = budget.current();
  INFO("worst residual ", worst, " J of scale ", budget.scale(),
       " J, residual change at the "
       "replacement step ",
       jump, " J; replaced strain ", r.replaced_strain, " J, replacement ", r.replacement,
       " J (kinetic ", r.replacement_kinetic, " J, the model's ", kinetic_change, " J), preload ",
       r.preload, " J, contacts took ", -r.work_contacts + r.preload, " J, block dissipation ",
       r.block_dissipation, " J");
  MESSAGE("elastic with replacement: worst residual ", worst / budget.scale(), " of ",
          budget.scale(), " J; step of replacement ", jump, " J against replacement ",
          r.replacement, " J (kinetic ", r.replacement_kinetic, ", strain ", -r.replaced_strain,
          "), preload ", r.preload, " J");
  REQUIRE(m.replacements.size() == 3);
  CHECK(std::abs(m.total_mass() / mass0 - 1.0) < 1e-13);
  CHECK(r.replaced_strain > 0.0);
  CHECK(std::abs(r.replacement_kinetic / kinetic_change - 1.0) < 1e-9);
  CHECK(r.replacement_potential == 0.0);  // no gravity
  CHECK(r.replacement ==
        doctest::Approx(r.replacement_kinetic - r.replaced_strain).scale(0).epsilon(1e-12));
  CHECK(r.preload > 0.0);
  CHECK(-r.work_contacts + r.preload > 0.0);  // contacts store or dissipate
  // Unbooked, the replacement would move the residual by |replacement| at once; booked, the
  // step of replacement moves it no more than the other steps do (the hypoelastic update's
  // per-step error, a few mJ here).
  CHECK(jump < 1e-2 * std::abs(r.replacement));
  CHECK(worst < 2e-3 * budget.scale());
}

TEST_CASE(
    "bedding slope with replacement: the budget closes, the handover gains nothing but "
    "the clusters' mass-centre shift") {
  // The tiny 2D bedding slope of test_landslide_scenes.cpp: the body slides on the 15° interface
  // and, without contact and element damping, elements break into particles within the run (the
  // budget is what is tested here, not why they fail: docs/coupling.md, "Element damping").
  // Once at one rate and once with the block nodes taking four substeps per particle step
  // (model_settings::node_substeps): the budget books the nodes' work at their substeps.
  for (const int substeps : {1, 4}) {
    CAPTURE(substeps);
    bedding::geometry g = bedding::small();
    g.particles_per_block = 6;
    g.dissipative = false;
    bedding::model<2> m(7);
    bedding::build<2>(m, g);
    m.settings.node_substeps = substeps;
    m.use_stable_time_step();
    m.settle(0.05);
    energy_budget<2> budget(25);
    double worst = 0.0, worst_closure = 0.0, worst_gain = -1e300, worst_jump = 0.0, last = 0.0;
    double lift = 0.0;  // Σ m g·(cluster mass centre − element centroid) at replacement
    std::size_t seen = 0;
    auto track = [&](const auto& model) {
      const energy_row& r = budget.current();
      worst = std::max(worst, std::abs(r.residual));
      worst_closure = std::max(worst_closure, std::abs(r.residual + r.block_dissipation));
      worst_gain = std::max(worst_gain, r.accounted() - r.work_supports - r.replacement_potential -
                                            budget.initial().mechanical());
      if (model.replacements.size() > seen)
        worst_jump = std::max(worst_jump, std::abs(r.residual - last));
      for (; seen < model.replacements.size(); ++seen) {
        const replacement_record& rec = model.replacements[seen];
        vec<2> centroid = vec<2>::Zero(), centre = vec<2>::Zero();
        for (bpcm::index n : model.blocks.elements.nodes[rec.element])
          centroid += model.blocks.nodes.x[n] / 3.0;
        double mass = 0.0;
        for (bpcm::index i = rec.first_particle; i < rec.first_particle + rec.particle_count; ++i) {
          centre += model.particles.m[i] * model.particles.x[i];
          mass += model.particles.m[i];
        }
        lift -= mass * model.gravity().dot(centre / mass - centroid);
      }
      last = r.residual;
    };
    m.run_until(1.2, budget, track);
    CHECK(m.last_step_substeps() == substeps);
    if (substeps == 1) {
      std::ofstream csv(std::string(BPCM_TEST_BINARY_DIR) + "/energy_budget_bedding.csv");
      csv.precision(10);
      energy_row::header(csv);
      for (const energy_row& row : budget.rows) row.write(csv);
      budget.current().write(csv);
    }
    const energy_row& r = budget.current();
    const double scale = budget.scale();
    const double handover = r.replacement_kinetic - r.replaced_strain + r.preload;
    INFO("steps ", m.step_count, ", replaced ", m.replacements.size(),
         " elements; worst |residual| ", worst, " J, worst |residual + block dissipation| ",
         worst_closure, " J, largest residual change at a replacement step ", worst_jump,
         " J, largest gain ", worst_gain, " J, of scale ", scale, " J; potential released ",
         budget.initial().potential - r.potential, " J, kinetic ",
         r.kinetic_translation + r.kinetic_rotation, " J, contacts took ",
         -r.work_contacts + r.preload, " J, block dissipation ", r.block_dissipation,
         " J; replacement ", r.replacement, " J: kinetic ", r.replacement_kinetic, " J, strain ",
         -r.replaced_strain, " J, potential ", r.replacement_potential, " J (clusters' lift ", lift,
         " J), preload ", r.preload, " J");
    MESSAGE("bedding: residual ", worst / scale, ", closure ", worst_closure / scale,
            ", gain without the lift ", worst_gain / scale, ", replacement step ",
            worst_jump / scale, " of ", scale, " J; replaced ", m.replacements.size(),
            "; replacement ", r.replacement, " J = kinetic ", r.replacement_kinetic, " − strain ",
            r.replaced_strain, " + potential ", r.replacement_potential, " (lift ", lift,
            "); preload ", r.preload, " J; block dissipation ", r.block_dissipation, " J");
    REQUIRE(m.replacements.size() > 0);
    CHECK(r.replaced_strain > 0.0);
    CHECK(r.preload > 0.0);
    // The work–energy balance closes to round-off; the residual itself is the blocks' plastic
    // work (positive: Mohr–Coulomb yielding dissipates), within 1 % of the energy scale.
    CHECK(worst_closure < 1e-9 * scale);
    CHECK(r.block_dissipation > 0.0);
    CHECK(worst < 0.01 * scale);
    CHECK(worst_jump < 1e-5 * scale);
    // The potential the replacement books is the lift of the clusters' mass centres, taken here
    // at x^{n+1}; random_cluster puts each cluster's mass centre on its element's centroid, so
    // both are round-off against the energy scale. With substeps, the element's mass leaves
    // nodes whose potential is taken at their own half step, x − ½h v, and enters particles
    // taken at x − ½Δt v: the budget books −m g·v ½(Δt − h) per replaced element, 2·10⁻⁵ of
    // the scale here.
    CHECK(std::abs(r.replacement_potential - lift) < (substeps == 1 ? 1e-9 : 1e-4) * scale);
    CHECK(std::abs(lift) < 1e-9 * scale);
    // The kinetic and strain handover with the preload makes no energy worth speaking of (here it
    // releases 67 J; the preload's softer springs can store more than the element's strain
    // energy, so it is not negative in every scene), and apart from the lift the energy accounted
    // for never exceeds the initial mechanical energy.
    CHECK(handover < 1e-4 * scale);
    CHECK(worst_gain < 1e-3 * scale);
  }
}

namespace handover {
template <int D, class Generation>
struct handover_case {
  static constexpr int dim = D;
  using generation = Generation;
};
using single_2d_case = handover_case<2, single_particle>;
using cluster_2d_case = handover_case<2, random_cluster>;
using single_3d_case = handover_case<3, single_particle>;
using cluster_3d_case = handover_case<3, random_cluster>;

/// The element nearest the centre of the block (one with a neighbour on every side).
template <class Model>
bpcm::index central_element(const Model& m, const vec<Model::D>& centre) {
  bpcm::index best = 0;
  double nearest = 1e300;
  for (bpcm::index e = 0; e < m.blocks.elements.size(); ++e) {
    vec<Model::D> c = vec<Model::D>::Zero();
    for (bpcm::index n : m.blocks.elements.nodes[e]) c += m.blocks.nodes.x[n];
    c /= Model::D + 1;
    if ((c - centre).norm() < nearest) nearest = (c - centre).norm(), best = e;
  }
  return best;
}
}  // namespace handover

TEST_CASE_TEMPLATE("replacing a moving, spinning, stressed element makes no energy", T,
                   handover::single_2d_case, handover::cluster_2d_case, handover::single_3d_case,
                   handover::cluster_3d_case) {
  // A prestressed elastic block translating, spinning at 10 rad/s and stretching; its central
  // element is replaced after a few steps. The budget books the handover: the kinetic change
  // (`replacement_kinetic`), of which `replacement_lumping` is what the lumped nodes carried
  // beyond the element's true mass distribution, the strain energy that leaves, and the preload
  // springs (`preload`, at the next detection). Kinetic + strain + preload must not rise, and the
  // particles' kinetic energy must not exceed the element's true one. The contact springs are
  // ten times softer than the rock, so the full Eq. 30 forces would store more than the
  // element's strain energy.
  constexpr int D = T::dim;
  using config = test::model_config<D, linear_elastic, typename T::generation>;
  model<config> m(5);
  if constexpr (std::is_same_v<typename T::generation, random_cluster>)
    m.generation_params.count = D == 2 ? 12 : 16;
  const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e9, 0.25)};
  vec<D> hi = vec<D>::Constant(0.6);
  hi[0] = 1.0;
  if constexpr (D == 2) {
    m.add_block(structured_rectangle(vec<2>(0, 0), hi, 5, 3), {2500.0, ep}, 0);
  } else {
    m.add_block(structured_box(vec<3>(0, 0, 0), hi, 5, 3, 3), {2500.0, ep}, 0);
  }
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e6;
  c.cohesion = 1e6;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  voigt sigma;
  sigma << -2e6, -1e6, -1.5e6, 4e5, 0.0, 0.0;
  if constexpr (D == 3) sigma[4] = -3e5, sigma[5] = 2e5;
  for (auto& s : m.blocks.elements.stress) s = sigma;
  const vec<D> centre = 0.5 * hi;
  angular<D> w;
  if constexpr (D == 2) {
    w = 10.0;
  } else {
    w = vec<3>(0.3, -0.4, 1.2).normalized() * 10.0;
  }
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    const vec<D> r = m.blocks.nodes.x[i] - centre;
    vec<D> v = dimension<D>::spin_velocity(w, r) + 0.3 * r;
    v[0] += 1.0;
    m.blocks.nodes.v[i] = v;
  }
  m.use_stable_time_step();
  const bpcm::index target = handover::central_element(m, centre);
  energy_budget<D> budget(0);
  energy_row before{};
  double model_kinetic_change = 0.0;
  long long replaced_at = -1;
  auto replace_one = [&](auto& model) {
    if (replaced_at >= 0 || model.step_count < 20) return;
    const double k = model.kinetic_energy();
    model.replace(target);
    model_kinetic_change = model.kinetic_energy() - k;
    replaced_at = model.step_count;
  };
  auto keep = [&](const auto& model) {
    if (replaced_at < 0 || model.step_count < replaced_at) before = budget.current();
  };
  m.run_until(40 * m.time_step(), keep, replace_one, budget);
  REQUIRE(m.replacements.size() == 1);
  const replacement_record& rec = m.replacements[0];
  const energy_row& r = budget.current();
  const double handover = r.replacement + r.preload;
  INFO("replacement ", r.replacement, " J: kinetic ", r.replacement_kinetic, " (lumping ",
       r.replacement_lumping, ", the model's ", model_kinetic_change, "), strain ",
       -r.replaced_strain, "; preload ", r.preload, " J (the element's strain energy ",
       rec.strain_energy, " J); handover ", handover, " J; scale ", budget.scale(), " J");
  MESSAGE(
      D, "D ",
      std::string(std::is_same_v<typename T::generation, random_cluster> ? "cluster" : "single"),
      ": kinetic ", r.replacement_kinetic, " J (lumping ", r.replacement_lumping, "), strain −",
      r.replaced_strain, " J, preload ", r.preload, " J of ", rec.strain_energy, " J: handover ",
      handover, " J");
  CHECK(before.replacement == 0.0);
  CHECK(r.replacement_kinetic == doctest::Approx(model_kinetic_change).epsilon(1e-9));
  CHECK(r.replacement_lumping < 0.0);
  CHECK(r.replacement_lumping == doctest::Approx(rec.kinetic_lumping).epsilon(1e-14));
  // The particles' kinetic energy is not above the element's true one.
  CHECK(r.replacement_kinetic - r.replacement_lumping <= 1e-12 * budget.scale());
  CHECK(r.replaced_strain == doctest::Approx(rec.strain_energy).epsilon(1e-12));
  CHECK(r.preload > 0.0);
  CHECK(r.preload <= rec.strain_energy * (1 + 1e-12));
  CHECK(handover <= 1e-12 * budget.scale());
}
