#pragma once
/// \file
/// Module header: input and output formats (Gmsh meshes, VTK files, CSV tables, LAMMPS data,
/// the checkpoint files of a model and of a DEM system). The observers that write them during a run
/// are in observe/.

#include "bpcm/io/checkpoint.hpp"
#include "bpcm/io/csv.hpp"
#include "bpcm/io/dem_checkpoint.hpp"
#include "bpcm/io/gmsh.hpp"
#include "bpcm/io/lammps_data.hpp"
#include "bpcm/io/vtk.hpp"
