#pragma once
/// \file
/// Module header: input and output (Gmsh meshes, VTK frames, CSV monitors, progress line).

#include "bpcm/io/checkpoint.hpp"
#include "bpcm/io/csv.hpp"
#include "bpcm/io/gmsh.hpp"
#include "bpcm/io/lammps_data.hpp"
#include "bpcm/io/model_output.hpp"
#include "bpcm/io/progress.hpp"
#include "bpcm/io/vtk.hpp"
