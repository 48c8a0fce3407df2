#pragma once
/// \file
/// Contact stiffness of particles from the elastic moduli (seed paper Eqs. 24–28), and the rule
/// that picks the modulus when the two bodies are of different materials
/// (docs/conventions.md, "Particle contacts").
///
///   particle–particle  K_n = E A_c/D_ij, K_t = G A_c/D_ij                       (Eq. 24)
///                      A_c = min(2R_i, 2R_j) (2D), π min(R_i, R_j)² (3D)        (Eq. 25)
///                      D_ij = R_i + R_j − O_ij                                  (Eq. 26)
///   particle–block     K_n = E A_c/R, K_t = G A_c/R, A_c = 2R (2D), πR² (3D)    (Eqs. 27–28)

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/law/contact_kinematics.hpp"

namespace bpcm {

/// Eq. 25: equivalent contact area of two particles (per metre in 2D).
template <int D>
double particle_particle_area(double ri, double rj) {
  const double r = std::min(ri, rj);
  if constexpr (D == 2) {
    return 2.0 * r;
  } else {
    return std::numbers::pi * r * r;
  }
}

/// Eq. 28: equivalent contact area of a particle on a block.
template <int D>
double particle_block_area(double r) {
  return dimension<D>::contact_area(r);
}

/// The equivalent area A_eq of a contact, used by both the stiffness and the strengths T·A_eq,
/// C·A_eq (Eqs. 19–21).
template <int D>
double equivalent_area(const contact_kinematics<D>& k) {
  switch (k.kind) {
    case contact_kind::particle_block:
      return particle_block_area<D>(k.radius_2);
    case contact_kind::particle_particle:
      return particle_particle_area<D>(k.radius_1, k.radius_2);
    default:  // block–block: the spring's tributary area
      return k.area;
  }
}

/// Block–block (semi-spring) stiffness: E A_s/L, G A_s/L, the same form as Eq. 27 with the
/// spring length L = h/κ in place of the particle radius.
inline contact_stiffness block_block_stiffness(double young, double shear, double area,
                                               double length) {
  require(area > 0.0 && length > 0.0, "block contact needs a positive area and length, got ", area,
          " and ", length);
  return {young * area / length, shear * area / length};
}

/// Eqs. 24–26. D_ij shrinks with the overlap; it is kept above a tenth of R_i + R_j so that a
/// deeply overlapping pair (a bad packing) does not get an unbounded stiffness.
template <int D>
contact_stiffness particle_particle_stiffness(double young, double shear, double ri, double rj,
                                              double overlap) {
  const double a = particle_particle_area<D>(ri, rj);
  const double d = std::max(ri + rj - overlap, 0.1 * (ri + rj));
  return {young * a / d, shear * a / d};
}

/// Eqs. 27–28.
template <int D>
contact_stiffness particle_block_stiffness(double young, double shear, double r) {
  const double a = particle_block_area<D>(r);
  return {young * a / r, shear * a / r};
}

/// Modulus of a particle–particle contact between materials of moduli `ea` and `eb`: the two
/// particle halves act as springs in series, so the contact modulus is the harmonic mean
/// 2 ea eb/(ea + eb) (equal radii), which is `ea` when both are the same material.
inline double series_modulus(double ea, double eb) {
  require(ea > 0.0 && eb > 0.0, "contact moduli must be positive, got ", ea, " and ", eb);
  return 2.0 * ea * eb / (ea + eb);
}

}  // namespace bpcm
