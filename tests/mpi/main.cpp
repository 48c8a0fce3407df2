// The doctest runner of the MPI tests, started by mpirun: MPI lives for the whole run, every
// rank runs every test case (their collective calls must match), only rank 0 reports, and the
// run fails when any rank's checks failed.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <bpcm/mpi/communicator.hpp>

int main(int argc, char** argv) {
  bpcm::mpi::environment mpi(argc, argv);
  bpcm::mpi::communicator world;
  doctest::Context context(argc, argv);
  if (world.rank() != 0) context.setOption("out", "/dev/null");
  const int failed = context.run();
  const bool any_failed = world.any(failed != 0);
  return any_failed ? 1 : 0;
}
