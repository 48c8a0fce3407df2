#pragma once
/// \file
/// Module header: time integration. The particle leap-frog integrator, the DEM system and the
/// coupled model that compose it with the blocks.

#include "bpcm/solve/dem_system.hpp"
#include "bpcm/solve/model.hpp"
#include "bpcm/solve/observer.hpp"
#include "bpcm/solve/particle_integrator.hpp"
