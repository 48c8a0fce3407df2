#pragma once
/// \file
/// Module header: the core vocabulary (types, errors, dimension traits, Voigt helpers, AABBs,
/// meshes, role concepts), the OpenMP loop macros and the stable time-step bound with its report.

#include "bpcm/core/aabb.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/config.hpp"
#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/morton.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/core/step_limit.hpp"
#include "bpcm/core/time_step.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"
