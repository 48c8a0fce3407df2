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
/// Threads: OMP_NUM_THREADS. Last line: particles=<N> steps=<S> seconds=<t>
/// particle_steps_per_s=<r> threads=<T> ke=<KE per particle>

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
int run(const options& o) {
  using namespace bpcm;
  const lammps_data data = read_lammps_data(o.data);
  dem_system<D, linear_spring_dashpot, no_damping, pocm> sys;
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

  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < o.steps; ++s) sys.step();
  const auto t1 = std::chrono::steady_clock::now();
  // Half-step velocities by particle id: the extra step may sort the store.
  std::vector<vec<D>> v_before(sys.particles.v.size());
  const std::vector<bpcm::index> ids_before = sys.particle_ids();
  for (std::size_t i = 0; i < v_before.size(); ++i)
    v_before[static_cast<std::size_t>(ids_before[i])] = sys.particles.v[i];
  sys.step();
  const std::vector<bpcm::index> ids = sys.particle_ids();
  double ke = 0.0;
  for (bpcm::index i = 0; i < sys.particles.size(); ++i) {
    const vec<D>& before = v_before[static_cast<std::size_t>(ids[static_cast<std::size_t>(i)])];
    ke += 0.5 * sys.particles.m[i] * (0.5 * (before + sys.particles.v[i])).squaredNorm();
  }
  const double n = static_cast<double>(sys.particles.size());
  const double seconds = std::chrono::duration<double>(t1 - t0).count();
  std::printf("contacts=%zu candidates=%zu rebuilds=%lld sorts=%ld chunks=%zu\n",
              sys.contacts().size(), sys.candidate_count(), sys.rebuilds(), sys.sorts(),
              sys.pair_chunks());
  std::printf("particles=%zu steps=%ld seconds=%.4f particle_steps_per_s=%.6g threads=%d ke=%.9g\n",
              static_cast<std::size_t>(n), o.steps, seconds,
              n * static_cast<double>(o.steps) / seconds, parallel_threads(), ke / n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main([&] {
    const options o = parse(argc, argv);
    return o.dim == 2 ? run<2>(o) : run<3>(o);
  });
}
