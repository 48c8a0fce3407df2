#pragma once
// A restart on fewer ranks inside one mpirun: the first Q = max(1, P − 1) ranks of the world
// form a communicator of their own and run the continuation; the others wait for them.
#include <algorithm>
#include <bpcm/mpi/communicator.hpp>

namespace bpcm::test {

template <class Fn>
void on_fewer_ranks(const mpi::communicator& world, Fn&& fn) {
  const int q = std::max(1, world.size() - 1);
  MPI_Comm sub = MPI_COMM_NULL;
  MPI_Comm_split(world.native(), world.rank() < q ? 0 : MPI_UNDEFINED, world.rank(), &sub);
  if (sub != MPI_COMM_NULL) {
    fn(mpi::communicator(sub));
    MPI_Comm_free(&sub);
  }
  MPI_Barrier(world.native());
}

}  // namespace bpcm::test
