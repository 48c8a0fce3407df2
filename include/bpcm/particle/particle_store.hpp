#pragma once
/// \file
/// Particles (discs in 2D, spheres in 3D) as a struct of arrays: the DEM degrees of freedom that
/// contact laws, the integrator and the replacement of blocks by particles all act on.
///
/// 2D is plane strain with unit thickness: a disc's mass is ρπR² per metre. The moment of inertia
/// is k m R² with k = ½ (disc) or ⅖ (sphere), from `dimension<D>::inertia_factor`.
/// Velocities are leap-frog half-step values (v at t − Δt/2 while forces at t are computed).

#include <cmath>
#include <cstdint>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

template <int D>
struct particle_store {
  static constexpr int dim = D;
  using traits = dimension<D>;

  std::vector<vec<D>> x;            ///< centre
  std::vector<vec<D>> v;            ///< velocity (half step)
  std::vector<rotation<D>> q;       ///< rotation state: angle (2D) or unit quaternion (3D)
  std::vector<angular<D>> w;        ///< angular velocity (half step)
  std::vector<double> r;            ///< radius
  std::vector<double> m;            ///< mass (per metre in 2D)
  std::vector<double> inertia;      ///< moment of inertia about the centre, k m r²
  std::vector<vec<D>> f;            ///< force accumulated in the current step
  std::vector<angular<D>> torque;   ///< torque accumulated in the current step
  std::vector<int> material;        ///< material id (indexes the contact parameter table)
  std::vector<std::uint8_t> fixed;  ///< 1: velocity and angular velocity are prescribed

  index size() const { return static_cast<index>(x.size()); }

  /// Appends a particle at rest of radius `radius` and density `density`; returns its index.
  index add(const vec<D>& centre, double radius, double density, int material_id = 0) {
    const index i = size();
    require(centre.allFinite(), "particle ", i, " has a non-finite centre (", centre.transpose(),
            ")");
    require(std::isfinite(radius) && radius > 0.0, "particle ", i, " radius must be positive, got ",
            radius);
    require(std::isfinite(density) && density > 0.0, "particle ", i,
            " density must be positive, got ", density);
    require(material_id >= 0, "particle ", i, " material id must be >= 0, got ", material_id);
    const double mass = density * traits::ball_volume(radius);
    x.push_back(centre);
    v.push_back(vec<D>::Zero());
    q.push_back(traits::identity_rotation());
    w.push_back(traits::zero_angular());
    r.push_back(radius);
    m.push_back(mass);
    inertia.push_back(traits::inertia_factor * mass * radius * radius);
    f.push_back(vec<D>::Zero());
    torque.push_back(traits::zero_angular());
    material.push_back(material_id);
    fixed.push_back(0);
    return i;
  }

  /// Prescribes the velocity and angular velocity of particle i (a loading platen, a held body).
  void prescribe(index i, const vec<D>& velocity,
                 const angular<D>& spin = dimension<D>::zero_angular()) {
    require(i >= 0 && i < size(), "particle ", i, " does not exist (", size(), " particles)");
    fixed[i] = 1;
    v[i] = velocity;
    w[i] = spin;
  }

  void clear_forces() {
    for (auto& fi : f) fi.setZero();
    for (auto& ti : torque) ti = traits::zero_angular();
  }

  /// Kinetic energy, translational plus rotational (with the stored half-step velocities).
  double kinetic_energy() const {
    double e = 0.0;
    for (index i = 0; i < size(); ++i) {
      e += 0.5 * m[i] * v[i].squaredNorm();
      if constexpr (D == 2) {
        e += 0.5 * inertia[i] * w[i] * w[i];
      } else {
        e += 0.5 * inertia[i] * w[i].squaredNorm();
      }
    }
    return e;
  }
};

}  // namespace bpcm
