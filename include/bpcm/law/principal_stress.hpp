#pragma once
/// \file
/// Principal stresses of a Voigt-6 stress, sorted σ1 ≤ σ2 ≤ σ3 (tension positive, docs/theory.md
/// §1.1), with the frame needed to rotate corrected values back (the correction is coaxial,
/// §1.7 step 5).
///
/// When σyz = σzx = 0 the z axis is principal: this is always so in plane strain, and the
/// in-plane pair comes from the closed form of §1.7 step 3 with σzz sorted in as the third
/// value. Otherwise a symmetric 3×3 eigen-solver gives the frame. The choice depends on the data,
/// not on the dimension, so block laws stay dimension-free.

#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Eigenvalues>

#include "bpcm/core/voigt.hpp"

namespace bpcm {

struct principal_frame {
  std::array<double, 3> sigma{};  ///< σ1 ≤ σ2 ≤ σ3
  bool z_principal = true;        ///< the closed in-plane form was used
  /// z-principal case: which slot each sorted value came from (0 = in-plane a (smaller),
  /// 1 = in-plane b (larger), 2 = σzz), and cos 2θ, sin 2θ of the direction θ of b from x.
  std::array<int, 3> slot{0, 2, 1};
  double cos2t = 1.0, sin2t = 0.0;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< general case: column k ↔ sigma[k]
};

inline principal_frame principal_decompose(const voigt& s) {
  using namespace voigt_slot;
  principal_frame f;
  if (s[yz] == 0.0 && s[zx] == 0.0) {
    const double p = 0.5 * (s[xx] + s[yy]);
    const double d = 0.5 * (s[xx] - s[yy]);
    const double r = std::hypot(d, s[xy]);
    if (r > 0.0) {
      f.cos2t = d / r;
      f.sin2t = s[xy] / r;
    }
    std::array<std::pair<double, int>, 3> v{{{p - r, 0}, {p + r, 1}, {s[zz], 2}}};
    // Three values: a small insertion sort keeps the slot tags with their values.
    if (v[1].first < v[0].first) std::swap(v[0], v[1]);
    if (v[2].first < v[1].first) std::swap(v[1], v[2]);
    if (v[1].first < v[0].first) std::swap(v[0], v[1]);
    for (int k = 0; k < 3; ++k) {
      f.sigma[k] = v[k].first;
      f.slot[k] = v[k].second;
    }
    return f;
  }
  f.z_principal = false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(stress_tensor(s));
  for (int k = 0; k < 3; ++k) f.sigma[k] = eig.eigenvalues()[k];  // ascending
  f.axes = eig.eigenvectors();
  return f;
}

/// Stress with the principal values `sigma` (same order as f.sigma) in the frame f.
inline voigt principal_compose(const principal_frame& f, const std::array<double, 3>& sigma) {
  using namespace voigt_slot;
  if (f.z_principal) {
    std::array<double, 3> by_slot{};
    for (int k = 0; k < 3; ++k) by_slot[f.slot[k]] = sigma[k];
    const double p = 0.5 * (by_slot[0] + by_slot[1]);
    const double r = 0.5 * (by_slot[1] - by_slot[0]);
    voigt s;
    s << p + r * f.cos2t, p - r * f.cos2t, by_slot[2], 0.0, 0.0, r * f.sin2t;
    return s;
  }
  const Eigen::Vector3d d(sigma[0], sigma[1], sigma[2]);
  return stress_voigt(f.axes * d.asDiagonal() * f.axes.transpose());
}

}  // namespace bpcm
