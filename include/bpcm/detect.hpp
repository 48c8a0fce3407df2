#pragma once
/// \file
/// Module header: contact detection. Broad phases (brute_force, pocm) produce candidate pairs;
/// particle_block_contacts / particle_pair_contacts turn them into contacts; verlet_skin says
/// when the candidates must be rebuilt.

#include "bpcm/detect/active_contact.hpp"
#include "bpcm/detect/brute_force.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/particle_block.hpp"
#include "bpcm/detect/particle_pair.hpp"
#include "bpcm/detect/periodic.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/detect/verlet.hpp"
