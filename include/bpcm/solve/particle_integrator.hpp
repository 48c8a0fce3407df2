#pragma once
/// \file
/// Central-difference (leap-frog) update of particles, translation and rotation
/// (docs/theory.md §2.2):
///
///   v^{n+½} = v^{n−½} + Δt · damp(F^n, v^{n−½})/m,      x^{n+1} = x^n + Δt v^{n+½}
///   ω^{n+½} = ω^{n−½} + Δt · damp(M^n, ω^{n−½})/I,      rotation state advanced by ω^{n+½}Δt
///
/// (angle in 2D, unit quaternion in 3D; a disc or a sphere has an isotropic inertia, so I ω̇ = M
/// holds without a gyroscopic term). The damping policy acts per component. `kick` scales the
/// velocity update: ½ on the first step from rest (v^{½} = v^0 + ½Δt a^0), 1 otherwise, so a
/// particle released at rest follows s = ½at² exactly under a constant force.
/// Fixed particles keep their prescribed velocities and are only moved; frozen particles
/// (fixed[i] == frozen_particle, LAMMPS `fix freeze`) keep their velocities too but never move:
/// the velocities still enter the contact dashpots, as in LAMMPS. With `lock_rotation` the
/// angular velocity stays zero (the paper's runs "without rotation"). Each particle is updated
/// on its own, so the loop is shared between threads (core/parallel.hpp).

#include <cstdint>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/particle/particle_store.hpp"

namespace bpcm {

/// Value of particle_store::fixed for a frozen particle: velocity kept, position never moved.
inline constexpr std::uint8_t frozen_particle = 2;

/// What the leap-frog integrates besides translation.
struct leapfrog_options {
  bool lock_rotation = false;  ///< keep ω = 0 (the paper's runs "without rotation")
  /// Advance the rotation state q by ω Δt. Spheres and discs interact through their centres
  /// only, so a run whose orientations nobody reads may skip it (in 3D the exact quaternion
  /// update with its sine and cosine is a large part of the integrator's cost).
  bool orientation = true;
};

namespace detail {
template <bool Orientation, int D, damping_policy Damping>
void leapfrog_loop(particle_store<D>& ps, double dt, const Damping& damping, bool lock_rotation,
                   double kick) {
  const double h = kick * dt;
  const index n = ps.size();
  BPCM_PARALLEL_FOR(n)
  for (index i = 0; i < n; ++i) {
    if (ps.fixed[i] == frozen_particle) continue;
    if (!ps.fixed[i]) {
      const double inv_m = 1.0 / ps.m[i];
      for (int k = 0; k < D; ++k) ps.v[i][k] += h * damping.damp(ps.f[i][k], ps.v[i][k]) * inv_m;
      if (lock_rotation) {
        ps.w[i] = dimension<D>::zero_angular();
      } else {
        const double inv_i = 1.0 / ps.inertia[i];
        if constexpr (D == 2) {
          ps.w[i] += h * damping.damp(ps.torque[i], ps.w[i]) * inv_i;
        } else {
          for (int k = 0; k < 3; ++k)
            ps.w[i][k] += h * damping.damp(ps.torque[i][k], ps.w[i][k]) * inv_i;
        }
      }
    }
    ps.x[i] += dt * ps.v[i];
    if constexpr (Orientation) dimension<D>::rotate(ps.q[i], ps.w[i], dt);
  }
}
}  // namespace detail

template <int D, damping_policy Damping>
void leapfrog_particles(particle_store<D>& ps, double dt, const Damping& damping,
                        leapfrog_options options, double kick = 1.0) {
  if (options.orientation) {
    detail::leapfrog_loop<true>(ps, dt, damping, options.lock_rotation, kick);
  } else {
    detail::leapfrog_loop<false>(ps, dt, damping, options.lock_rotation, kick);
  }
}

/// The full update, orientation included.
template <int D, damping_policy Damping>
void leapfrog_particles(particle_store<D>& ps, double dt, const Damping& damping,
                        bool lock_rotation, double kick = 1.0) {
  detail::leapfrog_loop<true>(ps, dt, damping, lock_rotation, kick);
}

}  // namespace bpcm
