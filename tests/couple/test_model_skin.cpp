// Reproducibility of bpcm::model: a run is bit-identical with and without a Verlet skin
// (model_settings::verlet_skin: candidates are reused between rebuilds, and the order of every
// force sum depends only on which pairs touch), on 1 and 2 threads, and across a
// checkpoint/restart, replacements, bonds and bond breaking included.
#include <doctest/doctest.h>

#include "model_config.hpp"

#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/solve/model.hpp>
#include <type_traits>
#if defined(_OPENMP)
#include <omp.h>
#endif

using namespace bpcm;

namespace {
template <int Dim, class Generation>
using skin_config = test::model_config<Dim, mohr_coulomb_softening, Generation>;
using skin_2d = skin_config<2, single_particle>;
using skin_3d = skin_config<3, random_cluster>;

block_material<mohr_coulomb_softening> soft_rock() {
  return test::softening_rock(1e8, 2e5);
}

contact_material contacts(double cohesion) {
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 25;
  c.tensile = cohesion;
  c.cohesion = cohesion;
  return c;
}

template <int D>
vec<D> point(double x, double y, double z) {
  vec<D> p;
  p[0] = x;
  p[1] = y;
  if constexpr (D == 3) p[2] = z;
  return p;
}

template <int D>
simplex_mesh<D> box_mesh(const vec<D>& lo, const vec<D>& hi, int nx, int ny, int nz) {
  if constexpr (D == 2)
    return structured_rectangle(lo, hi, nx, ny);
  else
    return structured_box(lo, hi, nx, ny, nz);
}

constexpr double radius = 0.05;

/// A fixed bed (material 0), a soft block on it (1) thrown at a bonded lattice of particles (2)
/// that moves towards it, under gravity. Everything moves a few radii in a few hundred steps,
/// so contacts form and break, and candidates leave and enter the skin.
template <class Config>
void build(model<Config>& m) {
  constexpr int D = Config::dim;
  const bpcm::index bed = m.add_block(
      box_mesh<D>(point<D>(-1.0, -0.3, -0.2), point<D>(3.0, 0.0, 0.5), 8, 1, 1), soft_rock(), 0);
  m.fix_body(bed);
  const bpcm::index block = m.add_block(
      box_mesh<D>(point<D>(0.3, 0.001, 0.0), point<D>(0.9, 0.3, 0.3), 3, 2, 1), soft_rock(), 1);
  const auto& b = m.blocks.bodies[block];
  for (bpcm::index n = b.first_node; n < b.first_node + b.node_count; ++n)
    m.blocks.nodes.v[n] = point<D>(4.0, -0.5, 0.0);
  const int nz = D == 3 ? 3 : 1;
  const double spacing = 1.98 * radius;
  std::vector<bpcm::index> lattice;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) {
        const bpcm::index p = m.add_particle(
            point<D>(1.05 + i * spacing, radius + 0.001 + j * spacing, radius + k * spacing),
            radius, 2000.0, 2);
        m.particles.v[p] = point<D>(-3.0, 0.2 * j, 0.1 * k);
        lattice.push_back(p);
      }
  for (int a = 0; a <= 2; ++a)
    for (int c = a; c <= 2; ++c) m.set_contact(a, c, brittle_mohr_coulomb::from(contacts(1e4)));
  for (std::size_t i = 0; i < lattice.size(); ++i)
    for (std::size_t j = i + 1; j < lattice.size(); ++j)
      if ((m.particles.x[lattice[i]] - m.particles.x[lattice[j]]).norm() < 1.01 * spacing)
        m.bond(lattice[i], lattice[j]);
  m.set_gravity(point<D>(0.0, -9.81, 0.0));
  m.generation_params = typename Config::generation::params{};
  if constexpr (requires { m.generation_params.count; }) m.generation_params.count = 6;
}

/// Everything a step produces, compared bit for bit.
template <class Config>
void require_identical(const model<Config>& a, const model<Config>& b) {
  REQUIRE(a.particles.size() == b.particles.size());
  CHECK(a.particles.x == b.particles.x);
  CHECK(a.particles.v == b.particles.v);
  CHECK(a.particles.w == b.particles.w);
  CHECK(a.blocks.nodes.x == b.blocks.nodes.x);
  CHECK(a.blocks.nodes.v == b.blocks.nodes.v);
  CHECK(a.blocks.elements.stress == b.blocks.elements.stress);
  REQUIRE(a.contacts().size() == b.contacts().size());
  for (std::size_t i = 0; i < a.contacts().size(); ++i) {
    CHECK(a.contacts()[i].key == b.contacts()[i].key);
    CHECK(a.contact_forces()[i].force == b.contact_forces()[i].force);
  }
  CHECK(a.block_contacts().size() == b.block_contacts().size());
  CHECK(a.history().size() == b.history().size());
  CHECK(a.kinetic_energy() == b.kinetic_energy());
  CHECK(a.time_step() == b.time_step());
  CHECK(a.replacements.size() == b.replacements.size());
}
}  // namespace

TEST_CASE_TEMPLATE("a Verlet skin changes no result of the coupled model, replacement included", T,
                   skin_2d, skin_3d) {
  model<T> plain(7), skinned(7);
  build(plain);
  build(skinned);
  plain.settings.verlet_skin = 0.0;
  skinned.settings.verlet_skin = 0.2 * radius;
  plain.use_stable_time_step();
  skinned.use_stable_time_step();
  const int steps = 300;
  std::size_t most_contacts = 0, most_block_contacts = 0;
  for (int s = 0; s < steps; ++s) {
    if (s == 120) {
      // A replacement in the middle of the run: new particles, new free facets.
      plain.replace(plain.blocks.bodies[1].first_element + 1);
      skinned.replace(skinned.blocks.bodies[1].first_element + 1);
    }
    plain.step();
    skinned.step();
    require_identical(plain, skinned);
    most_contacts = std::max(most_contacts, plain.contacts().size());
    most_block_contacts = std::max(most_block_contacts, plain.block_contacts().size());
  }
  MESSAGE("particle broad phases: ", skinned.particle_broad_phase_runs(), " of ",
          plain.particle_broad_phase_runs(),
          "; spring broad phases: ", skinned.spring_broad_phase_runs(), " of ",
          plain.spring_broad_phase_runs());
  // The scene did what the comparison needs: contacts of every kind, a replacement, motion.
  CHECK(most_contacts > 0);
  CHECK(most_block_contacts > 0);
  CHECK(plain.replacements.size() >= 1);
  CHECK(plain.particles.size() > 24);
  // Without a skin every detection runs the broad phase; with one, rebuilds are rarer, but
  // they do happen (things moved more than the skin allows).
  CHECK(plain.particle_broad_phase_runs() >= steps);
  CHECK(skinned.particle_broad_phase_runs() > 2);
  CHECK(skinned.particle_broad_phase_runs() < plain.particle_broad_phase_runs() / 2);
  CHECK(skinned.spring_broad_phase_runs() < plain.spring_broad_phase_runs() / 2);
}

TEST_CASE_TEMPLATE("with a skin, a scene at rest runs the broad phase once", T, skin_2d, skin_3d) {
  constexpr int D = T::dim;
  model<T> m(3);
  build(m);
  for (auto& v : m.particles.v) v.setZero();
  for (auto& v : m.blocks.nodes.v) v.setZero();
  m.set_gravity(vec<D>::Zero());
  m.settings.verlet_skin = 0.2 * radius;
  m.use_stable_time_step();
  const long long before = m.particle_broad_phase_runs();
  for (int s = 0; s < 50; ++s) m.step();
  CHECK(before == 1);
  CHECK(m.particle_broad_phase_runs() == 1);
  CHECK(m.spring_broad_phase_runs() == 1);
  // A replacement changes the facets and adds particles: the next detection rebuilds.
  m.replace(m.blocks.bodies[1].first_element);
  m.step();
  CHECK(m.particle_broad_phase_runs() == 2);
  CHECK(m.spring_broad_phase_runs() == 2);
}

TEST_CASE("a negative Verlet skin is rejected with its value") {
  model<skin_2d> m;
  build(m);
  m.settings.verlet_skin = -0.01;
  CHECK_THROWS_WITH(m.use_stable_time_step(),
                    doctest::Contains("verlet_skin must be >= 0, got -0.01"));
}

namespace {
void use_threads(int threads) {
#if defined(_OPENMP)
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

template <class Config>
bpcm::index intact_bonds(const model<Config>& m) {
  bpcm::index n = 0;
  const auto& h = m.history();
  for (bpcm::index i = 0; i < h.size(); ++i)
    if (h.keys()[static_cast<std::size_t>(i)].kind == contact_kind::particle_particle &&
        brittle_mohr_coulomb::intact<Config::dim>(h.state(i)))
      ++n;
  return n;
}
}  // namespace

TEST_CASE_TEMPLATE(
    "the coupled model is bit-identical on 1 and 2 threads and across a checkpoint/restart", T,
    skin_2d, skin_3d) {
  // Every loop threaded, however short, and chunks of 8 particles, so that many pairs cross
  // from one thread's chunk to another's.
  const long threshold = bpcm::parallel_min_iterations;
  bpcm::parallel_min_iterations = 1;
  const auto prepare = [](model<T>& m) {
    build(m);
    m.settings.verlet_skin = 0.2 * radius;
    m.settings.particles_per_chunk = 8;
    m.use_stable_time_step();
  };
  const auto run = [](model<T>& m, int threads, int from, int to) {
    use_threads(threads);
    for (int s = from; s < to; ++s) {
      if (s == 120) m.replace(m.blocks.bodies[1].first_element + 1);
      m.step();
    }
  };
  const int steps = 300;
  model<T> one(7), two(7);
  prepare(one);
  prepare(two);
  run(one, 1, 0, 1);
  const bpcm::index bonds_at_start = intact_bonds(one);
  run(one, 1, 1, steps);
  run(two, 2, 0, steps);
  require_identical(one, two);
  // The run covered what the comparison needs: a replacement, and bonds that broke.
  CHECK(one.replacements.size() >= 1);
  CHECK(bonds_at_start > 20);
  CHECK(intact_bonds(one) < bonds_at_start);
  // Half a run on 2 threads, a checkpoint one step after the replacement (its particles' first
  // contacts just initialised), read into a model built with another seed, the rest on 1 thread.
  model<T> first(7);
  prepare(first);
  run(first, 2, 0, 121);
  const std::vector<unsigned char> bytes = checkpoint_bytes(first);
  model<T> resumed(99);
  restore_checkpoint(resumed, bytes, "memory");
  run(resumed, 1, 121, steps);
  require_identical(one, resumed);
  bpcm::parallel_min_iterations = threshold;
  use_threads(2);
}
