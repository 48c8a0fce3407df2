#pragma once
/// \file
/// Module header: time integration. Damping policies, the particle leap-frog integrator, the
/// stable time step, the contact history and the DEM system that composes them.

#include "bpcm/solve/contact_history.hpp"
#include "bpcm/solve/damping.hpp"
#include "bpcm/solve/dem_system.hpp"
#include "bpcm/solve/energy.hpp"
#include "bpcm/solve/model.hpp"
#include "bpcm/solve/parallel.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/time_step.hpp"
#include "bpcm/solve/validation.hpp"
#include "bpcm/solve/viscous_damping.hpp"
#include "bpcm/solve/watchdog.hpp"
