#pragma once
/// \file
/// Gmsh `.msh` 4.1 ASCII input and output: read_gmsh<D>() and write_gmsh().

#include "bpcm/io/gmsh_reader.hpp"
#include "bpcm/io/gmsh_types.hpp"
#include "bpcm/io/gmsh_writer.hpp"
