// The coupled model decomposed over MPI ranks (mpi/distributed_model.hpp) against the same
// model on one rank, run by every rank beside the decomposed one: an elastic block dropped on a
// bed of discs, with more discs raining on it. Particles, block nodes, time steps and the
// kinetic energy agree bit for bit on 1 to 4 ranks, at one rate and with the block nodes
// substepped (multi-rate), and a checkpoint written on P ranks continues on 1 and P − 1. A weak
// block breaks: its failed elements are replaced by particles on every rank, each kept by the
// rank of its region, with the Eq. 30 preloads of one rank.
#include <doctest/doctest.h>

#include "../model_config.hpp"
#include "fewer_ranks.hpp"

#include <algorithm>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/mpi.hpp>
#include <bpcm/observe/energy_budget.hpp>
#include <filesystem>
#include <string>
#include <vector>

using namespace bpcm;

namespace model_ranks {

using coupled_config = test::model_config<2, linear_elastic, single_particle>;
using coupled_model = model<coupled_config>;
using decomposed_model = mpi::distributed_model<coupled_config>;
/// The weak softening block of the breaking cases, its failed elements replaced by `Generation`.
template <class Generation>
using breaking_config = test::model_config<2, mohr_coulomb_softening, Generation>;
template <class Generation>
using breaking_model = model<breaking_config<Generation>>;
template <class Generation>
using decomposed_breaking = mpi::distributed_model<breaking_config<Generation>>;

/// A block (8 × 3 cells of `rock`) thrown onto a bed of 32 × 6 discs in a tray of fixed discs,
/// 20 discs falling onto the block.
template <class Model>
Model thrown_block(const block_material<typename Model::block_law_type>& rock) {
  Model m;
  const double r = 0.05;
  contact_material c;
  c.young = 2e7;
  c.poisson = 0.25;
  c.friction_deg = 25;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  const auto fixed = [&m, r](double x, double y) {
    m.particles.prescribe(m.add_particle(vec<2>(x, y), r, 2500.0, 0), vec<2>::Zero());
  };
  for (int i = 0; i < 36; ++i) fixed(-1.75 + 0.1 * i, r);
  for (int j = 1; j < 10; ++j) fixed(-1.75, r + 0.1 * j), fixed(1.75, r + 0.1 * j);
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 32; ++i)
      m.add_particle(vec<2>(-1.55 + 0.1 * i + 0.02 * (j % 2), 0.151 + 0.1001 * j), r, 2500.0, 0);
  m.add_block(structured_rectangle(vec<2>(-0.8, 0.71), vec<2>(0.8, 1.01), 8, 3), rock, 0);
  for (bpcm::index n = 0; n < m.blocks.nodes.size(); ++n) m.blocks.nodes.v[n] = vec<2>(0.5, -2.0);
  for (int i = 0; i < 20; ++i) {
    const bpcm::index p = m.add_particle(vec<2>(-0.95 + 0.1 * i, 1.15 + 0.01 * i), r, 2500.0, 0);
    m.particles.v[p] = vec<2>(0.0, -3.0);
  }
  m.set_gravity(vec<2>(0.0, -9.81));
  m.settings.verlet_skin = 0.01;
  m.settings.particles_per_chunk = 32;  // many thread chunks, cut by the rank boundaries
  m.settings.retime_interval = 50;
  return m;
}

/// The weak softening block (strength 20 kPa) that breaks on the discs.
template <class Generation>
breaking_model<Generation> weak_block() {
  return thrown_block<breaking_model<Generation>>(test::softening_rock(5e7, 2e4));
}

/// An elastic block of Young's modulus `young`: stiff rock makes the block's elements set a step
/// far below the discs' springs, the scene for multi-rate stepping.
coupled_model coupled(double young, int node_substeps) {
  const linear_elastic::params rock{elastic_moduli::from_young_poisson(young, 0.25)};
  coupled_model m = thrown_block<coupled_model>({2500.0, rock});
  m.settings.replacement = false;
  m.settings.node_substeps = node_substeps;
  return m;
}

/// How many particles of `got` (gathered, by global id) differ from `want` in any quantity.
long long particles_differing(const particle_store<2>& got, const particle_store<2>& want) {
  REQUIRE(got.size() == want.size());
  long long n = 0;
  for (bpcm::index i = 0; i < got.size(); ++i)
    n += got.x[i] != want.x[i] || got.v[i] != want.v[i] || got.w[i] != want.w[i] ||
         got.q[i] != want.q[i];
  return n;
}

/// The one-rank and the decomposed run side by side: `steps` steps, checked at the end.
void run_both(double young, int node_substeps, long steps) {
  mpi::communicator world;
  coupled_model one = coupled(young, node_substeps);
  decomposed_model many(world, coupled(young, node_substeps));
  long long on_block = 0, substeps = 0;
  long long dt_differ = 0;
  for (long s = 0; s < steps; ++s) {
    one.step();
    many.step();
    long long n = 0;
    for (const auto& c : one.contacts()) n += c.key.kind == contact_kind::particle_block;
    on_block = std::max(on_block, n);
    substeps = std::max<long long>(substeps, one.last_step_substeps());
    dt_differ += many.time_step() != one.time_step();
  }
  CHECK(dt_differ == 0);
  CHECK(particles_differing(many.gather_model().particles, one.particles) == 0);
  CHECK(many.local().blocks.nodes.x == one.blocks.nodes.x);
  CHECK(many.local().blocks.nodes.v == one.blocks.nodes.v);
  CHECK(many.local().blocks.elements.stress == one.blocks.elements.stress);
  CHECK(many.kinetic_energy() == one.kinetic_energy());
  CHECK(many.contact_count() == static_cast<long long>(one.contacts().size()));
  CHECK(many.local().step_estimates() == one.step_estimates());
  CHECK(many.local().last_step_report().governing == one.last_step_report().governing);
  // The scene did what it is for: the block sits in the discs, the ranks share them.
  MESSAGE("E = ", young, ", node substeps ", node_substeps, ": most particle-block contacts ",
          on_block, ", most substeps taken ", substeps, ", redistributions ",
          many.redistributions());
  CHECK(on_block > 10);
  CHECK(many.redistributions() > 2);
  if (node_substeps != 1) CHECK(substeps > 1);
  if (world.size() > 1) {
    CHECK(many.owned_count() < many.global_count());
    CHECK(world.sum(many.owned_count()) == many.global_count());
  }
}

}  // namespace model_ranks

using namespace model_ranks;

TEST_CASE("a soft block thrown on a bed of discs: the decomposed model is bit-identical") {
  run_both(5e7, 1, 1500);
}

TEST_CASE("a stiff block, its nodes substepped: the decomposed multi-rate model is bit-identical") {
  SUBCASE("four substeps") {
    run_both(1e10, 4, 600);
  }
  SUBCASE("the split chosen from the rates") {
    run_both(1e10, 0, 600);
  }
}

TEST_CASE("a coupled checkpoint written on P ranks continues on one rank and on P − 1 ranks") {
  mpi::communicator world;
  const long first = 500, then = 500;
  coupled_model straight = coupled(5e7, 1);
  for (long s = 0; s < first + then; ++s) straight.step();
  decomposed_model many(world, coupled(5e7, 1));
  for (long s = 0; s < first; ++s) many.step();
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("bpcm_test_mpi_model_" + std::to_string(world.size()) + ".bpcm");
  many.write_checkpoint(file);
  coupled_model alone;
  read_checkpoint(alone, file);
  for (long s = 0; s < then; ++s) alone.step();
  CHECK(particles_differing(alone.particles, straight.particles) == 0);
  CHECK(alone.blocks.nodes.x == straight.blocks.nodes.x);
  test::on_fewer_ranks(world, [&](const mpi::communicator& fewer_ranks) {
    decomposed_model fewer(fewer_ranks, file);
    for (long s = 0; s < then; ++s) fewer.step();
    CHECK(particles_differing(fewer.gather_model().particles, straight.particles) == 0);
    CHECK(fewer.local().blocks.nodes.x == straight.blocks.nodes.x);
  });
  if (world.rank() == 0) std::filesystem::remove(file);
}

TEST_CASE_TEMPLATE("a weak block breaking on the discs: replacement on every rank, bit for bit",
                   Generation, single_particle, random_cluster) {
  mpi::communicator world;
  const long steps = 1500;
  breaking_model<Generation> one = weak_block<Generation>();
  decomposed_breaking<Generation> many(world, weak_block<Generation>());
  for (long s = 0; s < steps; ++s) one.step(), many.step();
  const breaking_model<Generation> whole = many.gather_model();
  CHECK(particles_differing(whole.particles, one.particles) == 0);
  CHECK(many.global_count() == one.particles.size());
  CHECK(whole.particle_origin == one.particle_origin);
  CHECK(many.local().blocks.nodes.x == one.blocks.nodes.x);
  CHECK(many.local().blocks.elements.alive == one.blocks.elements.alive);
  CHECK(many.kinetic_energy() == one.kinetic_energy());
  CHECK(many.contact_count() == static_cast<long long>(one.contacts().size()));
  CHECK(many.time_step() == one.time_step());
  REQUIRE(many.local().replacements.size() == one.replacements.size());
  long long records = 0;
  for (std::size_t k = 0; k < one.replacements.size(); ++k) {
    const auto &a = many.local().replacements[k], &b = one.replacements[k];
    records += a.element != b.element || a.first_particle != b.first_particle ||
               a.particle_count != b.particle_count || a.preload_energy != b.preload_energy;
  }
  CHECK(records == 0);
  // The scene did what it is for: elements failed, their particles were preloaded (Eq. 30).
  double preload = 0.0;
  for (const auto& r : one.replacements) preload += r.preload_energy;
  MESSAGE("replaced elements ", one.replacements.size(), ", particles ", one.particles.size(),
          ", preload energy ", preload, " J");
  CHECK(one.replacements.size() > 3);
  CHECK(preload > 0.0);
}

TEST_CASE("the energy budget of a decomposed breaking block, observed on rank 0, is one rank's") {
  mpi::communicator world;
  breaking_model<single_particle> one = weak_block<single_particle>();
  decomposed_breaking<single_particle> many(world, weak_block<single_particle>());
  energy_budget<2> alone, ranks;
  one.use_stable_time_step();  // as the decomposed model does on the whole model
  const double t_end = 700 * one.time_step();
  one.run_until(t_end, alone);
  many.run_until(t_end, ranks);
  if (world.rank() == 0) {
    const energy_row &a = alone.current(), &b = ranks.current();
    CHECK(b.step == a.step);
    CHECK(b.kinetic_translation == a.kinetic_translation);
    CHECK(b.kinetic_rotation == a.kinetic_rotation);
    CHECK(b.strain == a.strain);
    CHECK(b.potential == a.potential);
    CHECK(b.work_contacts == a.work_contacts);
    CHECK(b.work_internal == a.work_internal);
    CHECK(b.replacement == a.replacement);
    CHECK(b.preload == a.preload);
    CHECK(b.residual == a.residual);
    // The budget has something to say: energy released by replacement, stored by the preloads,
    // and it closes for plastic blocks (residual + block dissipation) to 1e-3 of its scale.
    MESSAGE("replacement ", a.replacement, " J, preload ", a.preload, " J, residual ", a.residual,
            " J, block dissipation ", a.block_dissipation, " J, scale ", alone.scale(), " J");
    CHECK(one.replacements.size() > 3);
    CHECK(a.preload > 0.0);
    CHECK(std::abs(a.residual + a.block_dissipation) <= 1e-3 * alone.scale());
  }
}

namespace model_ranks {

/// One row per call: the clock, and (with the whole model) the kinetic energy and particle count.
struct observed_row {
  long long step;
  double time, time_step, kinetic_energy;
  bpcm::index particles;
  bool operator==(const observed_row&) const = default;
};

/// Sampled: reads the whole model at every `every`-th step (its own due, solve/observer.hpp).
struct every_few_steps {
  long long every;
  std::vector<observed_row> rows;
  template <class Model>
  bool due(const Model& m) const {
    return m.step_count % every == 0;
  }
  template <class Model>
  void operator()(const Model& m) {
    if (!due(m)) return;
    rows.push_back({m.step_count, m.time, m.time_step(), m.kinetic_energy(), m.particles.size()});
  }
};

/// Reads the clock alone, after every step, from rank 0's part.
struct clock_reader {
  static constexpr bool whole_model = false;
  std::vector<observed_row> rows;
  template <class Model>
  void operator()(const Model& m) {
    rows.push_back({m.step_count, m.time, m.time_step(), 0.0, 0});
  }
};

}  // namespace model_ranks

TEST_CASE(
    "observers on rank 0: a sampled one reads the whole model when due, a clock reader "
    "every step") {
  mpi::communicator world;
  breaking_model<single_particle> one = weak_block<single_particle>();
  decomposed_breaking<single_particle> many(world, weak_block<single_particle>());
  one.use_stable_time_step();  // as the decomposed model does on the whole model
  const double t_end = 700 * one.time_step();
  every_few_steps sampled_one{25, {}}, sampled_many{25, {}};
  clock_reader clock_one, clock_many;
  one.run_until(t_end, sampled_one, clock_one);
  // Only rank 0's observers are read: the other ranks pass none.
  if (world.rank() == 0)
    many.run_until(t_end, sampled_many, clock_many);
  else
    many.run_until(t_end);
  if (world.rank() == 0) {
    CHECK(sampled_one.rows.size() >= 28);
    CHECK(sampled_many.rows == sampled_one.rows);
    CHECK(clock_one.rows.size() == static_cast<std::size_t>(one.step_count));
    CHECK(clock_many.rows == clock_one.rows);
    // The samples span the breaking: particles were added between the first and the last.
    CHECK(sampled_one.rows.back().particles > sampled_one.rows.front().particles);
  }
  CHECK(many.step_count() == one.step_count);
}

TEST_CASE_TEMPLATE(
    "a model decomposed right after a step that replaced elements continues as one "
    "rank (a restart across rank counts at a replacement)",
    Generation, single_particle, random_cluster) {
  mpi::communicator world;
  breaking_model<Generation> one = weak_block<Generation>();
  bool fixed_step = false;
  SUBCASE("the stable step") {}
  SUBCASE("a fixed step") {
    fixed_step = true;
  }
  // Step to the end of the first step that replaced elements, fixed_step: with the stable step in
  // use the new particles' first contacts are found and preloaded (Eq. 30) by the re-estimate
  // at the end of that step; with a fixed step they wait for the next step's detection, here
  // after the decomposition.
  if (fixed_step) one.set_time_step(0.5 * one.stable_time_step());
  while (one.replacements.empty() && one.step_count < 4000) one.step();
  REQUIRE(!one.replacements.empty());
  const std::size_t first_replaced = one.replacements.size();
  decomposed_breaking<Generation> many(world, one);
  for (long s = 0; s < 400; ++s) one.step(), many.step();
  const breaking_model<Generation> whole = many.gather_model();
  CHECK(particles_differing(whole.particles, one.particles) == 0);
  CHECK(many.local().blocks.nodes.x == one.blocks.nodes.x);
  CHECK(many.kinetic_energy() == one.kinetic_energy());
  REQUIRE(whole.replacements.size() == one.replacements.size());
  for (std::size_t k = 0; k < one.replacements.size(); ++k)
    CHECK(whole.replacements[k].preload_energy == one.replacements[k].preload_energy);
  MESSAGE("decomposed after ", first_replaced, " replacements; ", one.replacements.size(),
          " at the end");
  CHECK(one.replacements.front().preload_energy > 0.0);
}
