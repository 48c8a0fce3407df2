#pragma once
/// \file
/// Module header: constitutive laws. Block laws model `bpcm::block_law`.

#include "bpcm/law/elastic_moduli.hpp"
#include "bpcm/law/linear_elastic.hpp"
#include "bpcm/law/mohr_coulomb_softening.hpp"
#include "bpcm/law/principal_stress.hpp"
