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
/// Usage: bpcm_chute --data FILE [--steps 1000] [--dim 3] [--skin 0.1]
/// Threads: OMP_NUM_THREADS. Last line: particles=<N> steps=<S> seconds=<t>
/// particle_steps_per_s=<r> threads=<T> ke=<KE per particle>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/io/lammps_data.hpp"
#include "bpcm/law/linear_spring_dashpot.hpp"
#include "bpcm/solve/dem_system.hpp"
#include "bpcm/solve/parallel.hpp"

namespace {

struct options {
  std::string data;
  long steps = 1000;
  int dim = 3;
  double skin = 0.1;
};

options parse(int argc, char** argv) {
  options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      bpcm::require(i + 1 < argc, "bpcm_chute: option '", a, "' needs a value");
      return argv[++i];
    };
    if (a == "--data") {
      o.data = value();
    } else if (a == "--steps") {
      o.steps = std::stol(value());
    } else if (a == "--dim") {
      o.dim = std::stoi(value());
    } else if (a == "--skin") {
      o.skin = std::stod(value());
    } else {
      bpcm::fail("bpcm_chute: unknown option '", a, "'");
    }
  }
  bpcm::require(!o.data.empty(), "bpcm_chute: --data FILE is required");
  bpcm::require(o.steps > 0, "bpcm_chute: --steps must be positive, got ", o.steps);
  bpcm::require(o.dim == 2 || o.dim == 3, "bpcm_chute: --dim must be 2 or 3, got ", o.dim);
  return o;
}

template <int D>
int run(const options& o) {
  using namespace bpcm;
  const lammps_data data = read_lammps_data(o.data);
  dem_system<D, linear_spring_dashpot, no_damping, pocm> sys;
  const double kn = 2.0e5;
  sys.set_contact(0, 0, linear_spring_dashpot::params(kn, 2.0 / 7.0 * kn, 50.0, 0.0, 0.5));
  for (std::size_t i = 0; i < data.size(); ++i) {
    vec<D> x = data.x[i].head<D>();
    const double r = 0.5 * data.diameter[i];
    // LAMMPS's density is mass per volume (3D) or per area (2D), as bpcm's ball_volume.
    const bpcm::index p = sys.particles.add(x, r, data.density[i]);
    // LAMMPS integrates discs in 2D as spheres (nve/sphere, I = 0.4 m r²): do the same.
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
  sys.integrate_orientation = false;  // LAMMPS's sphere style has no orientation either
  sys.set_time_step(1.0e-4, true);

  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < o.steps; ++s) sys.step();
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<vec<D>> v_before = sys.particles.v;
  sys.step();
  double ke = 0.0;
  for (bpcm::index i = 0; i < sys.particles.size(); ++i)
    ke += 0.5 * sys.particles.m[i] *
          (0.5 * (v_before[static_cast<std::size_t>(i)] + sys.particles.v[i])).squaredNorm();
  const double n = static_cast<double>(sys.particles.size());
  const double seconds = std::chrono::duration<double>(t1 - t0).count();
  std::printf("contacts=%zu candidates=%zu rebuilds=%ld\n", sys.contacts().size(),
              sys.candidate_count(), sys.rebuilds());
  std::printf("particles=%zu steps=%ld seconds=%.4f particle_steps_per_s=%.6g threads=%d ke=%.9g\n",
              static_cast<std::size_t>(n), o.steps, seconds,
              n * static_cast<double>(o.steps) / seconds, parallel_threads(), ke / n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const options o = parse(argc, argv);
    return o.dim == 2 ? run<2>(o) : run<3>(o);
  } catch (const std::exception& e) {
    std::cerr << "bpcm: " << e.what() << "\n";
    return 2;
  }
}
