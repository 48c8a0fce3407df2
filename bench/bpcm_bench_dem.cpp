// Full DEM step per particle (detection with a Verlet skin, contact forces, gather, leap-frog)
// for a dense periodic packing of equal spheres (3D) or discs (2D) under gravity on a frozen
// base, with the chute contact law (LAMMPS gran/hooke/history parameters), N = 10^3 ... 10^5.
// Counters: particle_steps_per_s, contacts per particle, and the bytes the driver keeps per
// particle and per contact (the storage layout, from the element sizes).
#include <benchmark/benchmark.h>

#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <bpcm/solve/parallel.hpp>
#include <cmath>
#include <random>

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
  sys.set_time_step(1e-4, true);
  for (int s = 0; s < 20; ++s) sys.step();
}

template <int D>
void dem_step(benchmark::State& state) {
  chute_system<D> sys;
  fill<D>(sys, state.range(0));
  for (auto _ : state) sys.step();
  const double n = static_cast<double>(sys.particles.size());
  const double contacts = static_cast<double>(sys.contacts().size());
  state.counters["particles"] = n;
  state.counters["threads"] = parallel_threads();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["contacts_per_particle"] = contacts / n;
  // Per particle: the store (x, v, q, w, r, m, I, f, torque, material, fixed), the skin's
  // reference position, the gather offsets; per contact: the contact record, its force and two
  // torque slots, two gather entries, the history (keys and states, current and next), the key
  // list handed to the merge.
  using st = typename linear_spring_dashpot::template state<D>;
  const double per_particle = 4 * sizeof(vec<D>) + sizeof(rotation<D>) + 2 * sizeof(angular<D>) +
                              3 * sizeof(double) + sizeof(int) + 1 + sizeof(vec<D>) +
                              sizeof(bpcm::index);
  const double per_contact = sizeof(active_contact<D>) + sizeof(contact_force<D>) +
                             2 * sizeof(angular<D>) + 2 * sizeof(bpcm::index) +
                             2 * (sizeof(contact_key) + sizeof(st)) + sizeof(contact_key);
  state.counters["bytes_per_particle"] = per_particle;
  state.counters["bytes_per_contact"] = per_contact;
}
}  // namespace

BENCHMARK(dem_step<2>)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(40);
BENCHMARK(dem_step<3>)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_MAIN();
