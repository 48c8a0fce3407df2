#pragma once
/// \file
/// Umbrella header: everything but the optional CGAL component (include bpcm/cgal.hpp and link
/// bpcm::cgal for that).

#include "bpcm/block.hpp"
#include "bpcm/core.hpp"
#include "bpcm/couple.hpp"
#include "bpcm/detect.hpp"
#include "bpcm/geometry.hpp"
#include "bpcm/io.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh.hpp"
#include "bpcm/observe.hpp"
#include "bpcm/particle.hpp"
#include "bpcm/solve.hpp"
