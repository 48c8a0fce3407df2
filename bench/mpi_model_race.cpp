// The decomposed coupled model against itself on one rank (docs/mpi.md "The coupled model"): a
// weak block 6.4 m wide thrown onto a bed of discs breaks, its elements replaced by particles.
// Run it on one rank (with any number of threads) and under mpirun -np P: it prints the wall
// time of the stepping loop and the kinetic energy at the end, which is the same to the last
// digit on any number of ranks and threads (bench/mpi_model_race.sh races them).
//
//   bpcm_mpi_model_race [columns] [rows] [steps]      (default 320 24 600)
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "bpcm/bpcm.hpp"
#include "bpcm/mpi.hpp"

namespace {

struct config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::mohr_coulomb_softening;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};
using coupled_model = bpcm::model<config>;

coupled_model scene(int columns, int rows) {
  using bpcm::vec;
  coupled_model m;
  const double r = 0.05, width = 0.1 * columns;
  bpcm::contact_material c;
  c.young = 2e7;
  c.poisson = 0.25;
  c.friction_deg = 25;
  m.set_contact(0, 0, bpcm::brittle_mohr_coulomb::from(c));
  const auto fixed = [&m, r](double x, double y) {
    m.particles.prescribe(m.add_particle(vec<2>(x, y), r, 2500.0, 0), vec<2>::Zero());
  };
  for (int i = 0; i < columns + 4; ++i) fixed(-0.5 * width - 0.15 + 0.1 * i, r);
  for (int j = 1; j < rows + 4; ++j)
    fixed(-0.5 * width - 0.15, r + 0.1 * j), fixed(0.5 * width + 0.15, r + 0.1 * j);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i)
      m.add_particle(vec<2>(-0.5 * width + 0.05 + 0.1 * i + 0.02 * (j % 2), 0.151 + 0.1001 * j), r,
                     2500.0, 0);
  bpcm::mohr_coulomb_softening::properties p;
  p.elastic = bpcm::elastic_moduli::from_young_poisson(5e7, 0.25);
  p.cohesion = p.tension = 2e4;
  p.friction_deg = 30.0;
  const double bottom = 0.151 + 0.1001 * (rows - 1) + 0.06;
  m.add_block(bpcm::structured_rectangle(vec<2>(-0.25 * width, bottom),
                                         vec<2>(0.25 * width, bottom + 0.3), columns / 10, 3),
              {2500.0, bpcm::mohr_coulomb_softening::params(p)}, 0);
  for (bpcm::index n = 0; n < m.blocks.nodes.size(); ++n) m.blocks.nodes.v[n] = vec<2>(0.5, -2.0);
  m.set_gravity(vec<2>(0.0, -9.81));
  m.settings.verlet_skin = 0.01;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  bpcm::mpi::environment mpi(argc, argv);
  const bpcm::mpi::communicator world;
  const int columns = argc > 1 ? std::atoi(argv[1]) : 320;
  const int rows = argc > 2 ? std::atoi(argv[2]) : 24;
  const long steps = argc > 3 ? std::atol(argv[3]) : 600;
  bpcm::mpi::distributed_model<config> run(world, scene(columns, rows));
  const auto wall0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) run.step();
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall0;
  const double ke = run.kinetic_energy();
  if (world.rank() == 0)
    std::printf(
        "ranks=%d threads=%d particles=%lld replaced=%zu steps=%ld wall=%.3f s steps_per_s=%.4g "
        "kinetic_energy=%.17g\n",
        world.size(), bpcm::parallel_threads(), run.global_count(), run.local().replacements.size(),
        steps, wall.count(), static_cast<double>(steps) / wall.count(), ke);
  return 0;
}
