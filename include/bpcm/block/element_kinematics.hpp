#pragma once
/// \file
/// Kinematics shared by every simplex element, written once from its shape gradients
/// (docs/theory.md §2.1–2.3): velocity gradient, strain increment, the Jaumann rotation of stress,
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
/// out-of-plane components are zero. Written component by component (no 3×3 embedding): the
/// element step calls it once per element and step, and the result is the same to the last bit
/// as ½(L + Lᵀ)Δt with the shears doubled, because scaling by ½ and 2 is exact.
template <int D>
voigt strain_increment(const mat<D>& l, double dt) {
  voigt de;
  de[voigt_slot::xx] = l(0, 0) * dt;
  de[voigt_slot::yy] = l(1, 1) * dt;
  de[voigt_slot::xy] = (l(0, 1) + l(1, 0)) * dt;
  if constexpr (D == 3) {
    de[voigt_slot::zz] = l(2, 2) * dt;
    de[voigt_slot::yz] = (l(1, 2) + l(2, 1)) * dt;
    de[voigt_slot::zx] = (l(2, 0) + l(0, 2)) * dt;
  } else {
    de[voigt_slot::zz] = 0.0;
    de[voigt_slot::yz] = 0.0;
    de[voigt_slot::zx] = 0.0;
  }
  return de;
}

/// Jaumann rotation of the old stress for large rotations (docs/theory.md §1.7 step 1):
/// σ ← σ + (Wσ − σW)Δt with W = skew(L). Because σ is symmetric and W antisymmetric,
/// σW = −(Wσ)ᵀ, so the increment is M + Mᵀ with M = Wσ: one product instead of two, and no
/// 3×3 tensors. In 2D only the in-plane spin ω = W_xy acts: σzz is unchanged and the
/// out-of-plane shears (zero in plane strain) turn with ω. No branch on a zero spin: the
/// increment is then exactly zero.
template <int D>
voigt jaumann_rotated(const voigt& old, const mat<D>& l, double dt) {
  using namespace voigt_slot;
  const double sxx = old[xx], syy = old[yy], szz = old[zz];
  const double syz = old[yz], szx = old[zx], sxy = old[xy];
  voigt stress;
  const double a = 0.5 * (l(0, 1) - l(1, 0));  // W_xy
  if constexpr (D == 2) {
    stress[xx] = sxx + 2.0 * a * sxy * dt;
    stress[yy] = syy - 2.0 * a * sxy * dt;
    stress[zz] = szz;
    stress[xy] = sxy + a * (syy - sxx) * dt;
    stress[zx] = szx + a * syz * dt;
    stress[yz] = syz - a * szx * dt;
  } else {
    const double b = 0.5 * (l(1, 2) - l(2, 1));  // W_yz
    const double c = 0.5 * (l(2, 0) - l(0, 2));  // W_zx
    // W = [[0, a, −c], [−a, 0, b], [c, −b, 0]], M = Wσ; only the entries M + Mᵀ needs.
    const double m00 = a * sxy - c * szx, m11 = -a * sxy + b * syz, m22 = c * szx - b * syz;
    const double m01 = a * syy - c * syz, m10 = -a * sxx + b * szx;
    const double m12 = -a * szx + b * szz, m21 = c * sxy - b * syy;
    const double m20 = c * sxx - b * sxy, m02 = a * syz - c * szz;
    stress[xx] = sxx + 2.0 * m00 * dt;
    stress[yy] = syy + 2.0 * m11 * dt;
    stress[zz] = szz + 2.0 * m22 * dt;
    stress[xy] = sxy + (m01 + m10) * dt;
    stress[yz] = syz + (m12 + m21) * dt;
    stress[zx] = szx + (m20 + m02) * dt;
  }
  return stress;
}

/// In-place form of jaumann_rotated.
template <int D>
void jaumann_rotate(voigt& stress, const mat<D>& l, double dt) {
  stress = jaumann_rotated<D>(stress, l, dt);
}

/// The strain–displacement matrix B (Voigt-6 rows [xx, yy, zz, yz, zx, xy], engineering shear;
/// D columns per node), so that ε = B u for nodal displacements u stacked node by node
/// (docs/theory.md §2.1). The step itself works with ∇N directly; B is for assembling and checking.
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

/// Internal nodal forces f_i = −∫ B_iᵀσ dV = −V σ·∇N_i (docs/theory.md §2.2), with V the current
/// measure (area per unit thickness in 2D). Column i is the force on node i.
template <element E>
nodal_forces<E> internal_forces(const shape_gradient_matrix<E>& g, double volume,
                                const voigt& stress) {
  using namespace voigt_slot;
  mat<E::dim> s_d;  // the in-plane (2D) or full (3D) stress tensor, without a 3×3 detour
  if constexpr (E::dim == 2) {
    s_d << stress[xx], stress[xy], stress[xy], stress[yy];
  } else {
    s_d << stress[xx], stress[xy], stress[zx], stress[xy], stress[yy], stress[yz], stress[zx],
        stress[yz], stress[zz];
  }
  // Spelled out as f_ai = Σ_b (−V σ_ab) ∂N_i/∂x_b: the product of an expression with a fixed
  // small matrix is otherwise left as an out-of-line call in the element loop.
  const mat<E::dim> s_v = -volume * s_d;
  nodal_forces<E> f;
  for (int i = 0; i < E::nodes; ++i)
    for (int a = 0; a < E::dim; ++a) {
      double sum = s_v(a, 0) * g(0, i);
      for (int b = 1; b < E::dim; ++b) sum += s_v(a, b) * g(b, i);
      f(a, i) = sum;
    }
  return f;
}

/// Smallest altitude of the simplex: the altitude from node i is 1/|∇N_i| (2A/L_i for a
/// triangle, 3V/S_i for a tetrahedron), so h_min = min_i 1/|∇N_i| (docs/theory.md §2.3).
template <element E>
double smallest_altitude(const shape_gradient_matrix<E>& g) {
  double largest = 0.0;
  for (int i = 0; i < E::nodes; ++i) largest = std::max(largest, g.col(i).norm());
  return largest > 0.0 ? 1.0 / largest : std::numeric_limits<double>::infinity();
}

/// Lumped mass per node: each node takes an equal share ρV/n of the element's mass (FLAC3D's
/// diagonal mass matrix, docs/theory.md §2.2).
template <element E>
double lumped_node_mass(double density, double volume) {
  return density * volume / E::nodes;
}

}  // namespace bpcm
