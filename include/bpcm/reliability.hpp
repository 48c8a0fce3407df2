#pragma once
/// \file
/// Module header: checkpoint/restart, the watchdog and energy-budget observers, and the start
/// checks of a built scene (docs/reliability.md).

#include "bpcm/io/checkpoint.hpp"
#include "bpcm/solve/energy.hpp"
#include "bpcm/solve/validation.hpp"
#include "bpcm/solve/watchdog.hpp"
