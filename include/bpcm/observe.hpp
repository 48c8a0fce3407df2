#pragma once
/// \file
/// Module header: the observers of a run, the callables `obs(model)` that `model::run_until`
/// calls after every step (periodic calls, frames and monitors, checkpoints, the watchdog, the
/// energy budget), the progress line and the start checks of a built scene (docs/reliability.md).
/// The folder sits above solve/ and io/: an observer reads the model and writes through the
/// formats of io/.

#include "bpcm/observe/checkpoint_every.hpp"
#include "bpcm/observe/energy_budget.hpp"
#include "bpcm/observe/every.hpp"
#include "bpcm/observe/frames.hpp"
#include "bpcm/observe/monitors.hpp"
#include "bpcm/observe/progress.hpp"
#include "bpcm/observe/validation.hpp"
#include "bpcm/observe/watchdog.hpp"
