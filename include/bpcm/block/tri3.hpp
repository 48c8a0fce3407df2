#pragma once
/// \file
/// The 3-node constant-strain triangle (CST), plane strain with unit thickness (docs/theory.md
/// §2.1). It models `bpcm::element`; kinematics common to all simplices live in
/// element_kinematics.hpp.

#include <array>

#include "bpcm/core/dimension.hpp"

namespace bpcm {

struct tri3 {
  static constexpr int dim = 2;
  static constexpr int nodes = 3;
  static constexpr const char* name = "tri3";
  using coordinates = std::array<vec<2>, 3>;

  /// Signed area A (2A = (x2−x1)(y3−y1) − (x3−x1)(y2−y1)); positive for counter-clockwise nodes.
  static double signed_measure(const coordinates& x) {
    return 0.5 * ((x[1].x() - x[0].x()) * (x[2].y() - x[0].y()) -
                  (x[2].x() - x[0].x()) * (x[1].y() - x[0].y()));
  }

  /// ∂Ni/∂x = bi/(2A), ∂Ni/∂y = ci/(2A) with bi = y_j − y_k, ci = x_k − x_j (i, j, k cyclic).
  /// Column i is ∇Ni. The caller guarantees A ≠ 0 (bodies reject degenerate elements).
  static Eigen::Matrix<double, 2, 3> shape_gradients(const coordinates& x) {
    const double inv2a = 0.5 / signed_measure(x);
    Eigen::Matrix<double, 2, 3> g;
    for (int i = 0; i < 3; ++i) {
      const vec<2>& pj = x[(i + 1) % 3];
      const vec<2>& pk = x[(i + 2) % 3];
      g(0, i) = (pj.y() - pk.y()) * inv2a;
      g(1, i) = (pk.x() - pj.x()) * inv2a;
    }
    return g;
  }
};

}  // namespace bpcm
