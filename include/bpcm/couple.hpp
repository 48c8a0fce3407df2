#pragma once
/// \file
/// Module header: coupling of blocks and particles — particle–block force distribution, CDEM
/// semi-spring block contacts, and the replacement of failed elements by particles.

#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/couple/replacement.hpp"
#include "bpcm/couple/replacement_criterion.hpp"
#include "bpcm/couple/semi_spring.hpp"
