// The rock–soil slope at paper scale (examples/scenes/rsa_scene.hpp, 23,400 bonded discs, 19
// rock blocks) after its settling: STEPS steps on one rank (rank 0, the other ranks waiting) and
// the same steps decomposed among the ranks of mpirun (mpi/distributed_model.hpp), without
// observers, then GATHERS steps with an observer that reads the whole model after every step,
// gathered on rank 0 (docs/mpi.md "Observers, and the landslide examples under mpirun"). Prints
// the wall times, the speed-up of the decomposed steps and what one gather costs; the kinetic
// energy at the end is the one-rank run's to the last digit.
//
//   mpirun -np 2 --bind-to none bpcm_mpi_rsa_paper [steps] [gathers]     (default 3000 100)
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "bpcm/mpi.hpp"
#include "scenes/rsa_scene.hpp"

namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  bpcm::mpi::environment mpi(argc, argv);
  const bpcm::mpi::communicator world;
  const long steps = argc > 1 ? std::atol(argv[1]) : 3000;
  const long gathers = argc > 2 ? std::atol(argv[2]) : 100;
  const rsa::geometry g = rsa::paper();
  rsa::model m(g.seed);
  rsa::build(m, g);
  m.use_stable_time_step();
  m.settle(0.3, 0.8);
  m.use_stable_time_step();  // as rsa_slope chooses the split (one rate here) after settling
  bpcm::mpi::distributed_model<rsa::config> d(world, m);

  // One rank alone: rank 0 steps the whole model, the others wait at the barrier.
  MPI_Barrier(world.native());
  auto t0 = clock_type::now();
  if (world.rank() == 0)
    for (long s = 0; s < steps; ++s) m.step();
  const double one_rank = seconds_since(t0);
  MPI_Barrier(world.native());

  t0 = clock_type::now();
  for (long s = 0; s < steps; ++s) d.step();
  const double decomposed = seconds_since(t0);
  const double ke = d.kinetic_energy();

  // The same number of steps with and without an observer of the whole model after each.
  long long seen = 0;
  auto reader = [&seen](const rsa::model& whole) { seen += whole.particles.size(); };
  t0 = clock_type::now();
  for (long s = 0; s < gathers; ++s) d.step_with(d.local().blocks.damping, reader);
  const double observed = seconds_since(t0);
  t0 = clock_type::now();
  for (long s = 0; s < gathers; ++s) d.step();
  const double plain = seconds_since(t0);

  if (world.rank() == 0)
    std::printf(
        "ranks=%d steps=%ld one_rank=%.3f s decomposed=%.3f s speed_up=%.3f "
        "gather_ms=%.2f kinetic_energy=%.17g one_rank_kinetic_energy=%.17g\n",
        world.size(), steps, one_rank, decomposed, one_rank / decomposed,
        1e3 * (observed - plain) / static_cast<double>(gathers), ke, m.kinetic_energy());
  return 0;
}
