#pragma once
/// \file
/// Kinematics shared by every simplex element, written once from its shape gradients
/// (THEORY.md §2.1–2.3): velocity gradient, strain increment, the Jaumann rotation of stress,
/// internal nodal forces, lumped mass and the Courant length.

#include <algorithm>
#include <array>
#include <limits>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

template <element E>
using shape_gradient_matrix = Eigen::Matrix<double, E::dim, E::nodes>;

template <element E>
using nodal_forces = Eigen::Matrix<double, E::dim, E::nodes>;

/// Velocity gradient L = Σ v_i ⊗ ∇N_i (L_ab = ∂v_a/∂x_b), constant over a simplex.
template <element E>
mat<E::dim> velocity_gradient(const shape_gradient_matrix<E>& g,
                              const std::array<vec<E::dim>, E::nodes>& v) {
  mat<E::dim> l = mat<E::dim>::Zero();
  for (int i = 0; i < E::nodes; ++i) l.noalias() += v[i] * g.col(i).transpose();
  return l;
}

/// Strain increment Δε = sym(L)Δt in Voigt-6 with engineering shear; in plane strain the
/// out-of-plane components are zero.
template <int D>
voigt strain_increment(const mat<D>& l, double dt) {
  const mat<D> d = 0.5 * (l + l.transpose()) * dt;
  return strain_voigt(embed3<D>(d));
}

/// Jaumann rotation of the old stress for large rotations (THEORY.md §1.7 step 1):
/// σ ← σ + (Wσ − σW)Δt with W = skew(L). In 2D only the in-plane spin acts, so σzz is unchanged.
template <int D>
void jaumann_rotate(voigt& stress, const mat<D>& l, double dt) {
  const Eigen::Matrix3d w = embed3<D>(0.5 * (l - l.transpose()));
  if (w.isZero(0.0)) return;
  const Eigen::Matrix3d s = stress_tensor(stress);
  stress = stress_voigt(s + (w * s - s * w) * dt);
}

/// The strain–displacement matrix B (Voigt-6 rows [xx, yy, zz, yz, zx, xy], engineering shear;
/// D columns per node), so that ε = B u for nodal displacements u stacked node by node
/// (THEORY.md §2.1). The step itself works with ∇N directly; B is for assembling and checking.
template <element E>
Eigen::Matrix<double, 6, E::dim * E::nodes> b_matrix(const shape_gradient_matrix<E>& g) {
  Eigen::Matrix<double, 6, E::dim* E::nodes> b =
      Eigen::Matrix<double, 6, E::dim * E::nodes>::Zero();
  for (int i = 0; i < E::nodes; ++i) {
    const int c = E::dim * i;
    b(0, c) = g(0, i);      // εxx = ∂ux/∂x
    b(1, c + 1) = g(1, i);  // εyy = ∂uy/∂y
    b(5, c) = g(1, i);      // γxy = ∂ux/∂y + ∂uy/∂x
    b(5, c + 1) = g(0, i);
    if constexpr (E::dim == 3) {
      b(2, c + 2) = g(2, i);  // εzz
      b(3, c + 1) = g(2, i);  // γyz
      b(3, c + 2) = g(1, i);
      b(4, c) = g(2, i);  // γzx
      b(4, c + 2) = g(0, i);
    }
  }
  return b;
}

/// Internal nodal forces f_i = −∫ B_iᵀσ dV = −V σ·∇N_i (THEORY.md §2.2), with V the current
/// measure (area per unit thickness in 2D). Column i is the force on node i.
template <element E>
nodal_forces<E> internal_forces(const shape_gradient_matrix<E>& g, double volume,
                                const voigt& stress) {
  const Eigen::Matrix3d s = stress_tensor(stress);
  const mat<E::dim> s_d = s.template topLeftCorner<E::dim, E::dim>();
  return -volume * s_d * g;
}

/// Smallest altitude of the simplex: the altitude from node i is 1/|∇N_i| (2A/L_i for a
/// triangle, 3V/S_i for a tetrahedron), so h_min = min_i 1/|∇N_i| (THEORY.md §2.3).
template <element E>
double smallest_altitude(const shape_gradient_matrix<E>& g) {
  double largest = 0.0;
  for (int i = 0; i < E::nodes; ++i) largest = std::max(largest, g.col(i).norm());
  return largest > 0.0 ? 1.0 / largest : std::numeric_limits<double>::infinity();
}

/// Lumped mass per node: each node takes an equal share ρV/n of the element's mass (FLAC3D's
/// diagonal mass matrix, THEORY.md §2.2).
template <element E>
double lumped_node_mass(double density, double volume) {
  return density * volume / E::nodes;
}

}  // namespace bpcm
