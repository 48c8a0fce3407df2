#pragma once
/// \file
/// Stress and strain in Voigt-6 form in both dimensions, order [xx, yy, zz, yz, zx, xy].
/// Strains store engineering shear (γ = 2ε) in the last three slots; stresses store σ. In plane
/// strain σzz is live and takes part in the Mohr-Coulomb return, so block laws never branch on
/// the dimension (docs/conventions.md). Tension is positive.

#include <Eigen/Core>

#include "bpcm/core/dimension.hpp"

namespace bpcm {

using voigt = Eigen::Matrix<double, 6, 1>;

namespace voigt_slot {
inline constexpr int xx = 0, yy = 1, zz = 2, yz = 3, zx = 4, xy = 5;
}

/// Symmetric 3×3 tensor from a Voigt stress vector.
inline Eigen::Matrix3d stress_tensor(const voigt& s) {
  Eigen::Matrix3d t;
  t << s[0], s[5], s[4], s[5], s[1], s[3], s[4], s[3], s[2];
  return t;
}

/// Voigt stress vector from a symmetric 3×3 tensor (its upper triangle is read).
inline voigt stress_voigt(const Eigen::Matrix3d& t) {
  voigt s;
  s << t(0, 0), t(1, 1), t(2, 2), t(1, 2), t(0, 2), t(0, 1);
  return s;
}

/// Voigt strain (engineering shear) from a symmetric strain tensor.
inline voigt strain_voigt(const Eigen::Matrix3d& e) {
  voigt s;
  s << e(0, 0), e(1, 1), e(2, 2), 2.0 * e(1, 2), 2.0 * e(0, 2), 2.0 * e(0, 1);
  return s;
}

/// Symmetric strain tensor from Voigt strain (engineering shear).
inline Eigen::Matrix3d strain_tensor(const voigt& e) {
  Eigen::Matrix3d t;
  t << e[0], 0.5 * e[5], 0.5 * e[4], 0.5 * e[5], e[1], 0.5 * e[3], 0.5 * e[4], 0.5 * e[3], e[2];
  return t;
}

/// Embeds a D×D tensor into 3×3 (plane strain: zero out-of-plane components).
template <int D>
Eigen::Matrix3d embed3(const mat<D>& m) {
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  out.template topLeftCorner<D, D>() = m;
  return out;
}

/// The in-plane D-vector traction σ·n from a Voigt stress (Eq. 30: F = A σ n).
template <int D>
vec<D> traction(const voigt& s, const vec<D>& n) {
  const Eigen::Matrix3d t = stress_tensor(s);
  return (t.template topLeftCorner<D, D>() * n).eval();
}

}  // namespace bpcm
