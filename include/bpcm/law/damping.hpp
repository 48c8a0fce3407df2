#pragma once
/// \file
/// Damping policies for explicit time integration, applied per degree of freedom to the
/// unbalanced force (docs/theory.md §2.2). They model `bpcm::damping_policy` (core/concepts.hpp)
/// and serve both block nodes and particles.

#include <cmath>

#include "bpcm/core/error.hpp"

namespace bpcm {

/// No damping: dynamic runs and run-out validation, where local damping would slow free fall.
struct no_damping {
  double damp(double force, double /*velocity*/) const { return force; }
};

/// Local non-viscous (Cundall) damping: F_damp = −α |F| sign(v), so the damped force is
/// F − α|F| sign(v). It removes kinetic energy where a DOF moves against or with its unbalanced
/// force without a viscous constant that depends on frequency; for quasi-static runs FLAC uses
/// α = 0.8 (docs/theory.md §2.2). A DOF at rest (v = 0) is not damped.
struct local_damping {
  double alpha = 0.8;

  explicit local_damping(double a = 0.8) : alpha(a) {
    require(a >= 0.0 && a < 1.0, "local_damping: the coefficient alpha must be in [0, 1), got ", a);
  }
  double damp(double force, double velocity) const {
    const double s = velocity > 0.0 ? 1.0 : (velocity < 0.0 ? -1.0 : 0.0);
    return force - alpha * std::abs(force) * s;
  }
};

}  // namespace bpcm
