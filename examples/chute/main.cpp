/// The chute benchmark of LAMMPS (`in.chute`, docs/performance.md): a settled layer of spheres
/// (discs with --dim 2) on a frozen base, periodic in x and y, flowing under gravity tilted 26°,
/// with the contact law of `pair_style gran/hooke/history 200000 NULL 50 NULL 0.5 0`. The same
/// data file runs in LAMMPS and LIGGGHTS (bench/peers/run_peers.sh), so the kinetic energy per
/// particle after the same steps is compared one to one.
///
/// LAMMPS semantics kept here: kt = 2/7 kn (NULL), γt = 0 (dampflag 0 switches the tangential
/// dashpot off), the frozen atoms (type 2) keep the velocities of the file, which enter the
/// dashpots but never move them, and `ke` is the translational kinetic energy per atom at the
/// full step. bpcm's leap-frog holds v at half steps; the full-step velocity is the mean of the
/// two half steps around it, so one extra (untimed) step gives it.
///
/// 2D (--dim 2, bench/peers/chute2d/): LAMMPS `dimension 2` with `fix enforce2d`, periodic in x,
/// gravity tilted 26° away from -y. LAMMPS treats the discs as spheres in the plane: mass from
/// the data file's density per volume and I = 0.4 m r², both kept here.
///
/// Usage: bpcm_chute --data FILE [--steps 1000] [--dim 3] [--skin 0.1] [--sort N] [--shuffle SEED]
///        [--orientation] [--chunk N]
/// --chunk: particles per thread work chunk (particle_phase::particles_per_chunk; default 2048).
/// Threads: OMP_NUM_THREADS. Ranks: `mpirun -np P bpcm_chute ...` (built with bpcm::mpi) runs one
/// decomposed system (mpi/distributed_dem.hpp, docs/mpi.md) whose results are those of one rank
/// bit for bit; rank 0 prints. Last line: particles=<N> steps=<S> seconds=<t>
/// particle_steps_per_s=<r> threads=<T> ranks=<P> ke=<KE per particle>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/io/lammps_data.hpp"
#include "bpcm/law/linear_spring_dashpot.hpp"
#include "bpcm/solve/dem_system.hpp"
#include "cli.hpp"
#if defined(BPCM_HAS_MPI)
#include "bpcm/mpi.hpp"
#endif

namespace {

struct options {
  std::string data;
  long steps = 1000;
  int dim = 3;
  double skin = 0.1;
  long sort_every = 0;       ///< spatial sort every N Verlet rebuilds (0: never)
  bool orientation = false;  ///< integrate the quaternions too (nothing reads them here)
  unsigned shuffle = 0;      ///< nonzero: load the particles in a random order (this seed)
  std::size_t chunk = 0;     ///< particles per thread chunk (0: the engine's default)
};

options parse(int argc, char** argv) {
  options o;
  examples::command_line c("bpcm_chute",
                           "bpcm_chute --data FILE [--steps 1000] [--dim 2|3] [--skin 0.1] "
                           "[--sort N] [--shuffle SEED] [--orientation] [--chunk N]");
  c.option("--data", [&](const std::string& v) { o.data = v; });
  c.option("--steps",
           [&](const std::string& v) { o.steps = c.integer("--steps", v, 1, 1L << 40); });
  c.option("--dim",
           [&](const std::string& v) { o.dim = static_cast<int>(c.integer("--dim", v, 2, 3)); });
  c.option("--skin", [&](const std::string& v) { o.skin = c.number("--skin", v); });
  c.flag("--orientation", [&] { o.orientation = true; });
  c.option("--sort",
           [&](const std::string& v) { o.sort_every = c.integer("--sort", v, 0, 1L << 40); });
  c.option("--chunk", [&](const std::string& v) {
    o.chunk = static_cast<std::size_t>(c.integer("--chunk", v, 0, 1L << 40));
  });
  c.option("--shuffle", [&](const std::string& v) {
    o.shuffle = static_cast<unsigned>(c.integer("--shuffle", v, 0, 4294967295LL));
  });
  c.parse(argc, argv);
  bpcm::require(!o.data.empty(), "bpcm_chute: --data FILE is required");
  bpcm::require(o.skin >= 0.0, "bpcm_chute: --skin must be >= 0, got ", o.skin);
  return o;
}

template <int D>
using chute_system = bpcm::dem_system<D, bpcm::linear_spring_dashpot, bpcm::no_damping, bpcm::pocm>;

/// The scene of the data file, as every rank builds it.
template <int D>
chute_system<D> scene(const options& o) {
  using namespace bpcm;
  const lammps_data data = read_lammps_data(o.data);
  chute_system<D> sys;
  const double kn = 2.0e5;
  sys.set_contact(0, 0, linear_spring_dashpot::params(kn, 2.0 / 7.0 * kn, 50.0, 0.0, 0.5));
  // The file's order is the settled lattice's (already spatially coherent); --shuffle loads the
  // particles in a random order, as a generated or long-flowing packing would be stored.
  std::vector<std::size_t> load(data.size());
  std::iota(load.begin(), load.end(), std::size_t{0});
  if (o.shuffle != 0) std::shuffle(load.begin(), load.end(), std::mt19937(o.shuffle));
  for (const std::size_t i : load) {
    vec<D> x = data.x[i].head<D>();
    const double r = 0.5 * data.diameter[i];
    const bpcm::index p = sys.particles.add(x, r, data.density[i]);
    // LAMMPS's atom_style sphere keeps a sphere's mass in 2D too: read_data and write_data take
    // the density as mass per volume, m = ρ·4/3·π r³ (LAMMPS 29 Sep 2021, the Debian build the
    // race runs; even discs made with `set density/disc` are written as m / (4/3·π r³)).
    // bpcm's disc would be ρπr², 1.5× heavier for r = 0.5.
    if constexpr (D == 2)
      sys.particles.m[p] = data.density[i] * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    // LAMMPS integrates discs in 2D as spheres (nve/sphere without `disc`, I = 0.4 m r²): the same.
    sys.particles.inertia[p] = 0.4 * sys.particles.m[p] * r * r;
    sys.particles.v[p] = data.v[i].head<D>();
    if constexpr (D == 2) {
      sys.particles.w[p] = data.omega[i].z();
    } else {
      sys.particles.w[p] = data.omega[i];
    }
    if (data.type[i] == 2) sys.freeze(p);
  }
  for (int k = 0; k < D - 1; ++k) sys.box.set_axis(k, data.lo[k], data.hi[k]);
  const double tilt = 26.0 * std::numbers::pi / 180.0;
  sys.gravity = vec<D>::Zero();
  sys.gravity[0] = std::sin(tilt);
  sys.gravity[D - 1] = -std::cos(tilt);
  sys.skin = verlet_skin<D>(o.skin);
  sys.integrate_orientation = o.orientation;  // LAMMPS sphere style: no orientation
  sys.sort_every = o.sort_every;
  if (o.chunk > 0) sys.particles_per_chunk = o.chunk;
  sys.set_time_step(1.0e-4, true);
  return sys;
}

/// Kinetic energy per particle at the full step from the half-step velocities before and after
/// one step (both by particle id).
template <int D>
double full_step_ke(const std::vector<bpcm::vec<D>>& before, const std::vector<bpcm::vec<D>>& after,
                    const std::vector<double>& m) {
  double ke = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
    ke += 0.5 * m[i] * (0.5 * (before[i] + after[i])).squaredNorm();
  return ke / static_cast<double>(m.size());
}

struct run_result {
  std::size_t contacts = 0, candidates = 0, chunks = 0;
  long long rebuilds = 0;
  long sorts = 0;
  std::size_t particles = 0;
  double seconds = 0.0, ke = 0.0;
  int ranks = 1;
};

void report(const options& o, const run_result& r) {
  std::printf("contacts=%zu candidates=%zu rebuilds=%lld sorts=%ld chunks=%zu\n", r.contacts,
              r.candidates, r.rebuilds, r.sorts, r.chunks);
  std::printf(
      "particles=%zu steps=%ld seconds=%.4f particle_steps_per_s=%.6g threads=%d ranks=%d "
      "ke=%.9g\n",
      r.particles, o.steps, r.seconds,
      static_cast<double>(r.particles) * static_cast<double>(o.steps) / r.seconds,
      bpcm::parallel_threads(), r.ranks, r.ke);
}

template <int D>
int run(const options& o) {
  using namespace bpcm;
  chute_system<D> sys = scene<D>(o);
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < o.steps; ++s) sys.step();
  const auto t1 = std::chrono::steady_clock::now();
  // Half-step velocities by particle id: the extra step may sort the store.
  const auto by_id = [&sys] {
    std::vector<vec<D>> v(sys.particles.v.size());
    const std::vector<bpcm::index> ids = sys.particle_ids();
    for (std::size_t i = 0; i < v.size(); ++i)
      v[static_cast<std::size_t>(ids[i])] = sys.particles.v[i];
    return v;
  };
  const std::vector<vec<D>> before = by_id();
  sys.step();
  std::vector<double> m(sys.particles.m.size());
  const std::vector<bpcm::index> ids = sys.particle_ids();
  for (std::size_t i = 0; i < m.size(); ++i)
    m[static_cast<std::size_t>(ids[i])] = sys.particles.m[i];
  run_result r;
  r.contacts = sys.contacts().size();
  r.candidates = sys.candidate_count();
  r.rebuilds = sys.rebuilds();
  r.sorts = sys.sorts();
  r.chunks = sys.pair_chunks();
  r.particles = m.size();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.ke = full_step_ke<D>(before, by_id(), m);
  report(o, r);
  return 0;
}

#if defined(BPCM_HAS_MPI)
/// The same run decomposed among the ranks of mpirun (mpi/distributed_dem.hpp): bit for bit the
/// one-rank result; rank 0 prints. Needs --sort 0 (the store keeps the global order).
template <int D>
int run_ranks(const options& o, bpcm::mpi::communicator world) {
  using namespace bpcm;
  mpi::distributed_dem<D, linear_spring_dashpot, no_damping, pocm> sys(world, scene<D>(o));
  MPI_Barrier(world.native());
  const mpi::traffic start = sys.comm().sent();
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < o.steps; ++s) sys.step();
  MPI_Barrier(world.native());
  const auto t1 = std::chrono::steady_clock::now();
  // Communication of the timed steps, per step and rank (the mean and the busiest rank).
  const double steps = static_cast<double>(o.steps);
  const auto per_step = [&](long long mine) {
    const long long all = world.sum(mine);
    return std::pair{static_cast<double>(all) / steps / world.size(),
                     world.max(static_cast<double>(mine)) / steps};
  };
  const auto [messages, messages_max] = per_step(sys.comm().sent().messages - start.messages);
  const auto [bytes, bytes_max] = per_step(sys.comm().sent().bytes - start.bytes);
  const long long owned_max =
      static_cast<long long>(world.max(static_cast<double>(sys.owned_count())));
  const long long ghosts = world.sum(sys.ghost_count());
  const particle_store<D> before = sys.gather();
  sys.step();
  const particle_store<D> after = sys.gather();
  long long candidates = static_cast<long long>(sys.local().candidate_count());
  long long chunks = static_cast<long long>(sys.local().pair_chunks());
  candidates = world.sum(candidates);
  chunks = world.sum(chunks);
  const long long contacts = sys.contact_count();
  if (world.rank() != 0) return 0;
  run_result r;
  r.contacts = static_cast<std::size_t>(contacts);
  r.candidates = static_cast<std::size_t>(candidates);  // ghosts' pairs included
  r.chunks = static_cast<std::size_t>(chunks);
  r.rebuilds = sys.redistributions();
  r.particles = after.m.size();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.ke = full_step_ke<D>(before.v, after.v, after.m);
  r.ranks = world.size();
  report(o, r);
  std::printf(
      "ranks=%d owned_max=%lld ghosts_per_rank=%.6g messages_per_step=%.4g (max %.4g) "
      "bytes_per_step=%.6g (max %.6g) decompositions=%lld imbalance=%.4f\n",
      world.size(), owned_max, static_cast<double>(ghosts) / world.size(), messages, messages_max,
      bytes, bytes_max, sys.decompositions(), sys.imbalance());
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
#if defined(BPCM_HAS_MPI)
  bpcm::mpi::environment mpi(argc, argv);
#endif
  const int rc = examples::guarded_main([&] {
    const options o = parse(argc, argv);
#if defined(BPCM_HAS_MPI)
    const bpcm::mpi::communicator world;
    if (world.size() > 1) return o.dim == 2 ? run_ranks<2>(o, world) : run_ranks<3>(o, world);
#endif
    return o.dim == 2 ? run<2>(o) : run<3>(o);
  });
#if defined(BPCM_HAS_MPI)
  // An error on some ranks only would leave the others waiting in a collective call.
  if (rc != 0 && bpcm::mpi::communicator{}.size() > 1) MPI_Abort(MPI_COMM_WORLD, rc);
#endif
  return rc;
}
