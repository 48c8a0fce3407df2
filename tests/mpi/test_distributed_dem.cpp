// The DEM system decomposed over MPI ranks (mpi/distributed_dem.hpp) against the same system
// on one rank, run by every rank of this test beside the decomposed one: the positions,
// velocities and spins of every particle agree bit for bit, for the rank counts CTest starts it
// with (1 to 4). The scenes make that hard: a bonded 2D column that strikes a fixed block and
// breaks (bonds and particle–block contacts across ranks), and a 3D periodic chute layer with a
// frozen base (pairs across periodic faces that are also rank boundaries, particles that
// migrate). A restart gathers the run and goes on on another number of ranks.
#include <doctest/doctest.h>

#include <algorithm>
#include <bpcm/core/parallel.hpp>
#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/brittle_mohr_coulomb.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/mpi.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "fewer_ranks.hpp"

using namespace bpcm;

namespace {

using column_system = dem_system<2, brittle_mohr_coulomb, no_damping, pocm>;
using chute_system = dem_system<3, linear_spring_dashpot, no_damping, pocm>;

contact_material rock() {
  contact_material m;
  m.young = 5e7;
  m.poisson = 0.25;
  m.friction_deg = 30.0;
  m.tensile = 2e4;
  m.cohesion = 4e4;
  return m;
}

/// A bonded column of 24 × 16 discs just above a fixed floor block, thrown at it obliquely: the
/// bonds near the impact break, the rest of the column bounces and rotates.
column_system column() {
  column_system sys;
  const double r = 0.05, a = 2.0 * r;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nx = 24, ny = 16;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bpcm::index p = sys.particles.add(vec<2>(a * i - 1.2, r + 0.002 + a * j), r, 2500.0);
      sys.particles.v[p] = vec<2>(1.0 + 0.02 * u(rng), -4.0 + 0.02 * u(rng));
    }
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(rock()));
  contact_material floor = rock();
  floor.tensile = floor.cohesion = 0.0;
  sys.set_contact(0, 1, brittle_mohr_coulomb::from(floor));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bpcm::index p = j * nx + i;
      if (i + 1 < nx) sys.bond(p, p + 1);
      if (j + 1 < ny) sys.bond(p, p + nx);
    }
  sys.add_block(structured_rectangle({-3.0, -0.5}, {3.0, 0.0}, 12, 1), 1);
  sys.gravity = vec<2>(0.0, -9.81);
  sys.skin = verlet_skin<2>(0.01);
  sys.particles_per_chunk = 64;  // many thread chunks, cut by the rank boundaries
  sys.use_stable_time_step();
  return sys;
}

/// A chute layer: 12 × 10 × 5 spheres periodic in x and y on a frozen bottom row, gravity
/// tilted 26°, random initial velocities (LAMMPS chute contact law).
chute_system chute() {
  chute_system sys;
  sys.set_contact(0, 0, linear_spring_dashpot::params(2.0e5, 2.0 / 7.0 * 2.0e5, 50.0, 0.0, 0.5));
  const int nx = 12, ny = 10, nz = 5;
  const double a = 0.98;
  sys.box.set_axis(0, 0.0, nx * a);
  sys.box.set_axis(1, 0.0, ny * a);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const bpcm::index p = sys.particles.add(
            vec<3>(a * i + 0.01 * u(rng), a * j + 0.01 * u(rng), a * k), 0.5, 1.9099);
        sys.particles.v[p] = vec<3>(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng));
        if (k == 0) sys.freeze(p);
      }
  sys.gravity = vec<3>(0.43837115, 0.0, -0.89879405);
  sys.skin = verlet_skin<3>(0.1);
  sys.particles_per_chunk = 64;
  sys.set_time_step(1e-4, true);
  return sys;
}

#if defined(_OPENMP)
constexpr bool omp_enabled = true;
#else
constexpr bool omp_enabled = false;
#endif

template <int D>
struct mismatch {
  long long x = 0, v = 0, w = 0, q = 0;
};

/// How many particles of `got` (gathered, by global id) differ from `want` in each quantity.
template <int D>
mismatch<D> compare(const particle_store<D>& got, const particle_store<D>& want) {
  mismatch<D> m;
  REQUIRE(got.size() == want.size());
  for (bpcm::index i = 0; i < got.size(); ++i) {
    m.x += got.x[i] != want.x[i];
    m.v += got.v[i] != want.v[i];
    m.w += got.w[i] != want.w[i];
    if constexpr (D == 2)
      m.q += got.q[i] != want.q[i];
    else
      m.q += got.q[i].coeffs() != want.q[i].coeffs();
  }
  return m;
}

template <int D>
void check_identical(const particle_store<D>& got, const particle_store<D>& want) {
  const mismatch<D> m = compare(got, want);
  CHECK(m.x == 0);
  CHECK(m.v == 0);
  CHECK(m.w == 0);
  CHECK(m.q == 0);
}

template <class System>
long long intact_bonds(const System& sys) {
  long long intact = 0;
  sys.visit_pair_history([&](const contact_key&, const auto& st) {
    intact += brittle_mohr_coulomb::intact<2>(st) ? 1 : 0;
  });
  return intact;
}

}  // namespace

TEST_CASE("a bonded column breaking on a fixed block is bit-identical on any number of ranks") {
  mpi::communicator world;
  const long steps = 1200;
  column_system one = column();
  long long on_block = 0;  // the most particle–block contacts at one step
  for (long s = 0; s < steps; ++s) {
    one.step();
    long long n = 0;
    for (const auto& c : one.contacts()) n += c.key.kind == contact_kind::particle_block;
    on_block = std::max(on_block, n);
  }
  mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm> many(world, column());
  for (long s = 0; s < steps; ++s) many.step();
  const particle_store<2> whole = many.gather_system().particles;
  check_identical(whole, one.particles);
  CHECK(many.time() == one.time);
  CHECK(many.kinetic_energy() == one.particles.kinetic_energy());
  CHECK(many.contact_count() == static_cast<long long>(one.contacts().size()));
  // The scene did what it is for: bonds broke at the impact, contacts with the block, rebuilds.
  const long long bonds = 24 * 15 + 23 * 16;

  CHECK(intact_bonds(one) < bonds - 20);
  CHECK(intact_bonds(one) > 20);
  MESSAGE("intact bonds ", intact_bonds(one), " of ", bonds, ", most block contacts ", on_block);
  CHECK(on_block > 10);
  CHECK(many.redistributions() > 3);
  if (world.size() > 1) {
    CHECK(many.owned_count() < many.global_count());
    CHECK(world.sum(many.owned_count()) == many.global_count());
    CHECK(world.sum(many.ghost_count()) > 0);
  }
}

TEST_CASE("the reactions on a fixed block are one rank's on every rank and balance the impulse") {
  mpi::communicator world;
  const long steps = 1200;
  column_system one = column();
  mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm> many(world, column());
  const double dt = one.time_step();
  double mass = 0.0;
  vec<2> p0 = vec<2>::Zero();
  for (bpcm::index i = 0; i < one.particles.size(); ++i) {
    mass += one.particles.m[i];
    p0 += one.particles.m[i] * one.particles.v[i];
  }
  long long differ = 0;             // steps at which this rank's reactions are not one rank's
  vec<2> impulse = vec<2>::Zero();  // of the particles on the block, as the leap-frog kicks
  for (long s = 0; s < steps; ++s) {
    one.step();
    many.step();
    differ += many.local().block_nodes.f != one.block_nodes.f ? 1 : 0;
    vec<2> total = vec<2>::Zero();
    for (const vec<2>& f : many.local().block_nodes.f) total += f;
    impulse += (s == 0 ? 0.5 : 1.0) * dt * total;  // the first kick is a half one, from rest
  }
  CHECK(differ == 0);
  // Newton's third law over the run: what the block took, the particles lost beyond gravity's
  // impulse (the pairs' forces cancel), M Δv − M g Δt (N − ½) = −impulse.
  vec<2> p1 = vec<2>::Zero();
  for (bpcm::index i = 0; i < one.particles.size(); ++i)
    p1 += one.particles.m[i] * one.particles.v[i];
  const vec<2> lost = p1 - p0 - mass * one.gravity * dt * (static_cast<double>(steps) - 0.5);
  MESSAGE("impulse on the block ", impulse.transpose(), " N s, particles' ", lost.transpose());
  CHECK((impulse + lost).norm() <= 1e-9 * lost.norm());
  // The block stopped the column's fall (4 m/s down) and more.
  CHECK(impulse.y() < -4.0 * mass);
}

TEST_CASE("a periodic 3D chute layer is bit-identical on any number of ranks") {
  mpi::communicator world;
  const long steps = 600;
  chute_system one = chute();
  for (long s = 0; s < steps; ++s) one.step();
  mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm> many(world, chute());
  for (long s = 0; s < steps; ++s) many.step();
  check_identical(many.gather_system().particles, one.particles);
  CHECK(many.kinetic_energy() == one.particles.kinetic_energy());
  CHECK(many.contact_count() == static_cast<long long>(one.contacts().size()));
  bool across = false;
  for (const auto& c : one.contacts()) across = across || c.shift.norm() > 0.0;
  CHECK(across);  // pairs across the periodic faces
  CHECK(one.rebuilds() > 3);
  CHECK(many.redistributions() == one.rebuilds());  // the rebuilds in step with one rank
}

TEST_CASE("ranks × threads: two OpenMP threads per rank give the one-rank, one-thread result") {
  mpi::communicator world;
  const long steps = 300;
  chute_system one = chute();
  for (long s = 0; s < steps; ++s) one.step();
  const long min_iterations = parallel_min_iterations;
  // Two threads per rank where the ranks leave a core for them (1 or 2 ranks on this project's
  // 2-core machine); on more ranks the case runs one thread per rank.
  const int threads = world.size() <= 2 ? 2 : 1;
#if defined(_OPENMP)
  omp_set_num_threads(threads);
#endif
  parallel_min_iterations = 1;  // thread even this small scene's loops
  mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm> many(world, chute());
  for (long s = 0; s < steps; ++s) many.step();
  parallel_min_iterations = min_iterations;
  CHECK(parallel_threads() == (omp_enabled ? threads : 1));
#if defined(_OPENMP)
  omp_set_num_threads(1);
#endif
  check_identical(many.gather_system().particles, one.particles);
}

TEST_CASE(
    "a run on P ranks continues on one rank and on P − 1 ranks, from memory and from a file") {
  mpi::communicator world;
  const long first = 700, then = 700;
  column_system straight = column();
  for (long s = 0; s < first + then; ++s) straight.step();
  mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm> many(world, column());
  for (long s = 0; s < first; ++s) many.step();
  const column_system gathered = many.gather_system();
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("bpcm_test_mpi_" + std::to_string(world.size()) + ".bpcm");
  many.write_checkpoint(file);
  // One rank: the gathered scene as a plain system, and the file read into one (every rank of
  // this test reads it).
  column_system alone = gathered, read;
  read_checkpoint(read, file);
  for (long s = 0; s < then; ++s) alone.step(), read.step();
  check_identical(alone.particles, straight.particles);
  check_identical(read.particles, straight.particles);
  CHECK(alone.time == straight.time);
  CHECK(read.block_nodes.f == straight.block_nodes.f);
  // Q = max(1, P − 1) ranks, from the gathered scene and from the file (rank 0 reads it).
  test::on_fewer_ranks(world, [&](const mpi::communicator& fewer) {
    mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm> from_memory(fewer, gathered),
        from_file(fewer, file);
    CHECK(from_file.time() == many.time());
    for (long s = 0; s < then; ++s) from_memory.step(), from_file.step();
    check_identical(from_memory.gather_system().particles, straight.particles);
    check_identical(from_file.gather_system().particles, straight.particles);
    CHECK(from_file.local().block_nodes.f == straight.block_nodes.f);
  });
  if (world.rank() == 0) std::filesystem::remove(file);
  // A file rank 0 cannot read, or cannot write: every rank stops with rank 0's error.
  using decomposed = mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm>;
  CHECK_THROWS_WITH_AS(decomposed(world, std::filesystem::path("/nonexistent/c.bpcm")),
                       "bpcm: checkpoint /nonexistent/c.bpcm: cannot open for reading",
                       bpcm::error);
  CHECK_THROWS_WITH_AS(many.write_checkpoint("/nonexistent/c.bpcm"),
                       "bpcm: checkpoint /nonexistent/c.bpcm: cannot open /nonexistent/c.bpcm.tmp "
                       "for writing",
                       bpcm::error);
}

TEST_CASE(
    "recursive coordinate bisection shares the weight evenly and finds the ranks near a point") {
  mpi::communicator world;
  std::mt19937 rng(static_cast<unsigned>(17 + world.rank()));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> w(1, 5);
  std::vector<vec<3>> x(4000);
  std::vector<long long> weight(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = vec<3>(4.0 * u(rng), 2.0 * u(rng), u(rng) * u(rng));  // denser near z = 0
    weight[i] = w(rng);
  }
  const auto p =
      mpi::rcb_partition<3>::build(world, x, weight, vec<3>(0.0, 0.0, 0.0), vec<3>(4.0, 2.0, 1.0));
  std::vector<long long> load(static_cast<std::size_t>(world.size()), 0);
  long long total = 0;
  bool near_has_owner = true, far_is_alone = true;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int owner = p.owner(x[i]);
    load[static_cast<std::size_t>(owner)] += weight[i];
    total += weight[i];
    bool found = false;
    p.near(x[i], 0.0, [&](int r) { found = found || r == owner; });
    near_has_owner = near_has_owner && found;
  }
  // A point far outside the box, beyond any cut by more than the reach, has one rank near it.
  int count = 0;
  p.near(vec<3>(-100.0, -100.0, -100.0), 1.0, [&](int) { ++count; });
  far_is_alone = count == 1;
  world.sum(load);
  total = world.sum(total);
  const double mean = static_cast<double>(total) / world.size();
  for (long long l : load) CHECK(std::abs(static_cast<double>(l) - mean) < 0.01 * mean);
  CHECK(near_has_owner);
  CHECK(far_is_alone);
  // Every rank is near a point on a cut plane's far side by less than the reach.
  if (world.size() > 1) {
    const auto& root = p.nodes().front();
    vec<3> on = vec<3>(2.0, 1.0, 0.5);
    on[root.axis] = root.cut + 1e-9;
    std::vector<int> ranks;
    p.near(on, 1e-6, [&](int r) { ranks.push_back(r); });
    CHECK(ranks.size() >= 2);
  }
}

/// The particles of `whole` whose ids are listed, in that order (the rest of the scene kept).
template <class System>
System part_of(System whole, const std::vector<bpcm::index>& ids) {
  const auto pick = [&ids](auto& v) {
    std::remove_reference_t<decltype(v)> kept;
    for (bpcm::index i : ids) kept.push_back(v[static_cast<std::size_t>(i)]);
    v = std::move(kept);
  };
  particle_store<3>& ps = whole.particles;
  pick(ps.x), pick(ps.v), pick(ps.q), pick(ps.w), pick(ps.r), pick(ps.m), pick(ps.inertia);
  pick(ps.f), pick(ps.torque), pick(ps.material), pick(ps.fixed);
  return whole;
}

TEST_CASE("a scene built in parts, no rank holding the whole, runs as the whole scene") {
  mpi::communicator world;
  const long steps = 300;
  chute_system one = chute();
  for (long s = 0; s < steps; ++s) one.step();
  // Rank r builds every P-th particle, from the r-th: parts scattered over the whole layer.
  std::vector<bpcm::index> ids;
  for (bpcm::index i = world.rank(); i < one.particles.size(); i += world.size()) ids.push_back(i);
  chute_system part = part_of(chute(), ids);
  CHECK(part.particles.size() == static_cast<bpcm::index>(ids.size()));
  mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm> many(world, std::move(part),
                                                                        ids);
  CHECK(many.global_count() == one.particles.size());
  for (long s = 0; s < steps; ++s) many.step();
  check_identical(many.gather_system().particles, one.particles);
  // Parts that claim one id twice, or ids out of order, are refused on every rank.
  std::vector<bpcm::index> backwards(ids.rbegin(), ids.rend());
  CHECK_THROWS_WITH_AS((mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm>(
                           world, part_of(chute(), backwards), backwards)),
                       doctest::Contains("must ascend"), bpcm::error);
  std::vector<bpcm::index> first_twice = ids;
  first_twice.front() = 0;  // on every rank but 0 another rank's particle
  if (world.size() > 1)
    CHECK_THROWS_WITH_AS((mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm>(
                             world, part_of(chute(), ids), first_twice)),
                         doctest::Contains("more than one part"), bpcm::error);
}

TEST_CASE("a bond between particles of two ranks beyond the ghost reach stops every rank") {
  mpi::communicator world;
  column_system sys;
  for (int i = 0; i < 40; ++i) sys.particles.add(vec<2>(0.25 * i, 0.0), 0.1, 2500.0);
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(rock()));
  sys.bond(0, 39);  // 9.75 m apart: the two ends of the row go to different ranks
  sys.skin = verlet_skin<2>(0.01);
  sys.set_time_step(1e-5, true);
  if (world.size() == 1) {
    CHECK_NOTHROW(mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm>(world, sys));
  } else {
    CHECK_THROWS_WITH_AS(
        (mpi::distributed_dem<2, brittle_mohr_coulomb, no_damping, pocm>(world, sys)),
        doctest::Contains("reaches beyond the ghost layer"), bpcm::error);
  }
}

TEST_CASE("distributed_dem refuses a scene it cannot keep in the one-rank order") {
  mpi::communicator world;
  chute_system sys = chute();
  sys.sort_every = 5;
  CHECK_THROWS_WITH_AS(
      (mpi::distributed_dem<3, linear_spring_dashpot, no_damping, pocm>(world, std::move(sys))),
      doctest::Contains("bpcm: distributed_dem needs sort_every = 0 (got 5)"), bpcm::error);
}
