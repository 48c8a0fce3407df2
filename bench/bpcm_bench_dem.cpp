// Full DEM step per particle (detection with a Verlet skin, contact forces, gather, leap-frog)
// for a dense periodic packing of equal spheres (3D) or discs (2D) under gravity on a frozen
// base, with the chute contact law (LAMMPS gran/hooke/history parameters), N = 10^3 ... 10^6.
// The store is sorted spatially (Morton order) at every 10th Verlet rebuild, the first one
// included; orientations are not integrated (nothing reads them).
// Counters: particle_steps_per_s, contacts per particle, and the bytes the driver keeps per
// particle and per contact (the storage layout, from the element sizes).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bpcm/core/parallel.hpp>
#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <cmath>
#include <random>

#include <malloc.h>

namespace {
using namespace bpcm;

template <int D>
using chute_system = dem_system<D, linear_spring_dashpot, no_damping, pocm>;

/// About n particles on a square (cubic) lattice of spacing 0.98 d, periodic along all axes but
/// the last, bottom layer frozen, random velocities; settled for a few steps.
template <int D>
void fill(chute_system<D>& sys, long n) {
  const double kn = 2.0e5;
  sys.set_contact(0, 0, linear_spring_dashpot::params(kn, 2.0 / 7.0 * kn, 50.0, 0.0, 0.5));
  const double a = 0.98;
  const int nz = 10;
  const int side =
      std::max(4, static_cast<int>(std::lround(std::pow(double(n) / nz, 1.0 / (D - 1)))));
  for (int k = 0; k < D - 1; ++k) sys.box.set_axis(k, 0.0, side * a);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int ny = D == 3 ? side : 1;
  for (int z = 0; z < nz; ++z)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < side; ++i) {
        vec<D> x;
        x[0] = a * i + 0.01 * u(rng);
        if constexpr (D == 3) x[1] = a * j + 0.01 * u(rng);
        x[D - 1] = a * z;
        const bpcm::index p = sys.particles.add(x, 0.5, 1.9099);
        for (int k = 0; k < D; ++k) sys.particles.v[p][k] = 0.5 * u(rng);
        if (z == 0) sys.freeze(p);
      }
  sys.gravity = vec<D>::Zero();
  sys.gravity[0] = 0.43837115;
  sys.gravity[D - 1] = -0.89879405;
  sys.skin = verlet_skin<D>(0.1);
  sys.integrate_orientation = false;
  sys.sort_every = 10;
  sys.set_time_step(1e-4, true);
  for (int s = 0; s < 20; ++s) sys.step();
}

/// Heap bytes in use (glibc), to measure what the driver really keeps.
double heap_in_use() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  return static_cast<double>(mallinfo2().uordblks);
#else
  return 0.0;
#endif
}

template <int D>
void dem_step(benchmark::State& state) {
  const double heap0 = heap_in_use();
  chute_system<D> sys;
  fill<D>(sys, state.range(0));
  const double heap = heap_in_use() - heap0;
  for (auto _ : state) sys.step();
  const double n = static_cast<double>(sys.particles.size());
  const double contacts = static_cast<double>(sys.contacts().size());
  const double candidates = static_cast<double>(sys.candidate_count());
  state.counters["particles"] = n;
  state.counters["threads"] = parallel_threads();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["contacts_per_particle"] = contacts / n;
  state.counters["candidates_per_particle"] = candidates / n;
  // Layout (element sizes). Per particle: the store (x, v, q, w, r, m, I, f, torque, material,
  // fixed), the skin's reference position, the positions of the last contact evaluation, the
  // packed centre and radius of the pair kernel, the CSR offset. Per candidate pair: the two
  // indices, the image code, the in-contact and cross-chunk flags, the reduced mass, the state,
  // the force record, the torque slot of a pair across thread chunks (the CSR entries of those
  // pairs, 4 bytes each, are in the measured heap only).
  using st = typename linear_spring_dashpot::template state<D>;
  const double per_particle = 5 * sizeof(vec<D>) + sizeof(rotation<D>) + 2 * sizeof(angular<D>) +
                              3 * sizeof(double) + sizeof(int) + 1 + (D + 1) * sizeof(double) +
                              sizeof(bpcm::index);
  const double per_candidate = 2 * sizeof(bpcm::index) + 3 + sizeof(double) + sizeof(st) +
                               sizeof(contact_force<D>) + sizeof(angular<D>);
  state.counters["bytes_per_particle"] = per_particle;
  state.counters["bytes_per_candidate"] = per_candidate;
  state.counters["bytes_per_contact"] = per_candidate * candidates / std::max(contacts, 1.0);
  // Measured: all heap the driver holds (buffers included), per particle.
  state.counters["heap_bytes_per_particle"] = heap / n;
}
}  // namespace

BENCHMARK(dem_step<2>)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK(dem_step<3>)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_MAIN();
