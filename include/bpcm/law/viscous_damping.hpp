#pragma once
/// \file
/// Viscous normal contact damping from a restitution coefficient e as a damping *policy*
/// (docs/theory.md §3.5): a dashpot on every contact's normal direction with the damping ratio
/// ζ = −ln e/√(π² + ln² e), which makes a linear-spring impact rebound with e. It does not damp
/// the degrees of freedom directly (damp() returns the force unchanged), so free flight and
/// sliding are not slowed. The coefficient is the lag-corrected one of law/restitution.hpp.
///
/// The policy applies one e to every contact and takes the place of the node and particle
/// damping policy. The contact laws also take a restitution per material pair
/// (`contact_material::restitution`), which works with any damping policy (local damping while
/// settling, for instance); the two dashpots add when both are given.
/// Models `bpcm::contact_damping_policy`.

#include "bpcm/core/concepts.hpp"
#include "bpcm/law/restitution.hpp"

namespace bpcm {

struct viscous_normal_damping {
  double restitution = 1.0;
  double zeta = 0.0;  ///< fraction of critical damping

  explicit viscous_normal_damping(double e)
      : restitution(e), zeta(restitution_damping_ratio(e, "viscous_normal_damping")) {}
  double damp(double force, double /*velocity*/) const { return force; }
  double normal_dashpot(double kn, double reduced_mass, double dt) const {
    return lagged_dashpot(zeta, kn, reduced_mass, dt);
  }
};

static_assert(contact_damping_policy<viscous_normal_damping>);

}  // namespace bpcm
