#pragma once
/// \file
/// Module header: mesh generators (structured rectangles and boxes) and the locality
/// renumbering of a mesh (Morton order of nodes and cells).

#include "bpcm/mesh/locality.hpp"
#include "bpcm/mesh/structured.hpp"
