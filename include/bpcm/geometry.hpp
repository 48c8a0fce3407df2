#pragma once
/// \file
/// Module header: closest-feature and distance kernels (the paper's Eqs. 1–10).

#include "bpcm/geometry/distance.hpp"
#include "bpcm/geometry/narrow_phase.hpp"
#include "bpcm/geometry/region.hpp"
