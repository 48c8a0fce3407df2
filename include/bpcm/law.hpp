#pragma once
/// \file
/// Module header: constitutive laws. Block laws model `bpcm::block_law`; contact laws model
/// `bpcm::contact_law`; damping policies model `bpcm::damping_policy`. The contact history
/// carries the laws' contact states from step to step.

#include "bpcm/law/brittle_mohr_coulomb.hpp"
#include "bpcm/law/contact_batch.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/damping.hpp"
#include "bpcm/law/elastic_moduli.hpp"
#include "bpcm/law/linear_elastic.hpp"
#include "bpcm/law/linear_spring_dashpot.hpp"
#include "bpcm/law/mohr_coulomb_softening.hpp"
#include "bpcm/law/principal_stress.hpp"
#include "bpcm/law/restitution.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/law/viscous_damping.hpp"
