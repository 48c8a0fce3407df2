#pragma once
/// \file
/// The 4-node constant-strain tetrahedron (docs/theory.md §2.1). It models `bpcm::element`; the
/// kinematics common to all simplices live in element_kinematics.hpp.

#include <array>

#include <Eigen/LU>

#include "bpcm/core/dimension.hpp"

namespace bpcm {

struct tet4 {
  static constexpr int dim = 3;
  static constexpr int nodes = 4;
  static constexpr const char* name = "tet4";
  using coordinates = std::array<vec<3>, 4>;

  /// Signed volume V = det J / 6, J = [x2−x1, x3−x1, x4−x1] (columns); positive when node 4
  /// lies on the side of face 1-2-3 that (x2−x1)×(x3−x1) points to.
  static double signed_measure(const coordinates& x) {
    return (x[1] - x[0]).cross(x[2] - x[0]).dot(x[3] - x[0]) / 6.0;
  }

  /// The rows of J⁻¹ are ∇N2, ∇N3, ∇N4 and ∇N1 = −(∇N2 + ∇N3 + ∇N4). Column i is ∇Ni. The
  /// caller guarantees V ≠ 0 (bodies reject degenerate elements).
  static Eigen::Matrix<double, 3, 4> shape_gradients(const coordinates& x) {
    Eigen::Matrix3d j;
    j.col(0) = x[1] - x[0];
    j.col(1) = x[2] - x[0];
    j.col(2) = x[3] - x[0];
    const Eigen::Matrix3d inv = j.inverse();
    Eigen::Matrix<double, 3, 4> g;
    g.rightCols<3>() = inv.transpose();
    g.col(0) = -(g.col(1) + g.col(2) + g.col(3));
    return g;
  }
};

}  // namespace bpcm
