#pragma once
/// \file
/// Module header: particles (discs in 2D, spheres in 3D) as a struct of arrays.

#include "bpcm/particle/packing.hpp"
#include "bpcm/particle/particle_store.hpp"
