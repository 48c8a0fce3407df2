#pragma once
/// \file
/// The optional MPI component (target bpcm::mpi, `find_package(bpcm CONFIG REQUIRED COMPONENTS
/// mpi)`): a DEM system decomposed among MPI ranks by recursive coordinate bisection, with ghost
/// layers and results identical bit for bit to one rank (docs/mpi.md). Not part of bpcm.hpp: it
/// needs <mpi.h>.

#include "bpcm/mpi/communicator.hpp"
#include "bpcm/mpi/distributed_dem.hpp"
#include "bpcm/mpi/distributed_model.hpp"
#include "bpcm/mpi/rcb.hpp"
