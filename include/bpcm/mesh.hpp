#pragma once
/// \file
/// Module header: mesh generators (structured rectangles and boxes).

#include "bpcm/mesh/structured.hpp"
