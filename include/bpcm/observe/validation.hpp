#pragma once
/// \file
/// Checks of a built scene before its run starts, for what no single `add_*` call can see.

#include <algorithm>

#include "bpcm/core/error.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/solve/model.hpp"

namespace bpcm {

/// Throws if any particle overlaps another particle or a block by more than `max_fraction` of
/// its radius (of the smaller radius for a pair). A large initial overlap is a packing or
/// placement error: the first step would turn it into a spring force of k·overlap and fire the
/// particles apart. Runs the model's contact detection (as stable_time_step() does).
template <class Config>
void check_initial_overlaps(model<Config>& m, double max_fraction = 0.1) {
  require(max_fraction >= 0.0, "check_initial_overlaps: the bound must be >= 0, got ",
          max_fraction);
  (void)m.stable_time_step();  // detects the contacts
  for (const auto& c : m.contacts()) {
    const index a = c.key.a, b = c.key.b;
    if (c.key.kind == contact_kind::particle_particle) {
      const double r = std::min(m.particles.r[a], m.particles.r[b]);
      require(c.overlap <= max_fraction * r, "particles ", a, " and ", b, " overlap by ", c.overlap,
              " m at the start, more than ", max_fraction, " of the smaller radius ", r, " m");
    } else if (c.key.kind == contact_kind::particle_block) {
      const double r = m.particles.r[a];
      require(c.overlap <= max_fraction * r, "particle ", a, " overlaps block element ", b, " by ",
              c.overlap, " m at the start, more than ", max_fraction, " of its radius ", r, " m");
    }
  }
}

}  // namespace bpcm
