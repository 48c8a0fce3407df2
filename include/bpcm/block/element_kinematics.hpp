#pragma once
/// \file
/// Kinematics shared by every simplex element, written once from its shape gradients
/// (docs/theory.md §2.1–2.3): velocity gradient, strain increment, the Jaumann rotation of stress,
/// internal nodal forces, lumped mass and the smallest altitude.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/voigt.hpp"
#include "bpcm/law/elastic_moduli.hpp"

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

/// The velocity gradient of the half-step velocity v^{n−½} on the midpoint configuration
/// x^{n−½} = x^n − ½Δt v^{n−½} of the motion from x^{n−1} to x^n that v^{n−½} is, from the
/// gradients g at x^n: v is linear over the simplex, so on x^{n−½} its gradient is
/// L_n (I − ½Δt L_n)⁻¹ with L_n its gradient on x^n. The strain increment is then second-order
/// accurate, and exactly zero for a rigid rotation R over the step (the gradient is
/// 2(R − I)(R + I)⁻¹/Δt, the Cayley transform of R: skew). L_n itself is (I − Rᵀ)/Δt there,
/// whose symmetric part (1 − cos θ)/Δt is a spurious stretch of every turning element (a free
/// tri3 block spinning at 40 rad/s gained 35 % of its energy in 1 s, docs/theory.md §1.7).
template <element E>
mat<E::dim> midstep_velocity_gradient(const shape_gradient_matrix<E>& g,
                                      const std::array<vec<E::dim>, E::nodes>& v, double dt) {
  constexpr int D = E::dim;
  const mat<D> l = velocity_gradient<E>(g, v);
  return l * (mat<D>::Identity() - 0.5 * dt * l).inverse();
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

namespace detail {
template <int D>
voigt cayley_rotated(const voigt& old, const mat<D>& l, double s);
}  // namespace detail

/// Jaumann rotation of the old stress for large rotations (docs/theory.md §1.7 step 1), the
/// objective rate σ̇ = Wσ − σW integrated with the rotation of Hughes & Winget (1980, Int. J.
/// Numer. Methods Eng. 15:1862–1867): σ ← Q σ Qᵀ, Q = (I − ½WΔt)⁻¹(I + ½WΔt), W = skew(L).
/// Q is orthogonal (the Cayley transform of WΔt), so the stress keeps its invariants exactly
/// however fast the element turns. The first-order form σ + (Wσ − σW)Δt grows the deviator by
/// about 2(ωΔt)² per step: a free block spinning at 60 rad/s under its centrifugal stress gained
/// 20 % of its energy in 1 s that way (tests/io/test_energy_budget.cpp). In 2D only the in-plane
/// spin W_xy acts: σzz is unchanged, the in-plane part turns by 2φ and the out-of-plane shears
/// (zero in plane strain) by φ, with cos φ, sin φ of the Cayley angle (tan(φ/2) = W_xy Δt/2).
/// No branch on a zero spin: Q is then exactly I.
template <int D>
voigt jaumann_rotated(const voigt& old, const mat<D>& l, double dt) {
  return detail::cayley_rotated<D>(old, l, 0.5 * dt);
}

/// The stress turned over half the step: the square root of jaumann_rotated's Q, the same axis
/// and half the angle. With K = ½WΔt and k its axial vector, Q turns by 2 atan|k|, and the
/// Cayley transform of K/(1 + √(1 + |k|²)) by atan|k| (tan(θ/2) = tan θ/(1 + √(1 + tan² θ))), so
/// two half turns are exactly one. The element step turns the old stress half-way, adds the
/// increment of the midpoint configuration there, and turns the sum the rest of the way
/// (docs/theory.md §1.7).
template <int D>
voigt jaumann_half_rotated(const voigt& old, const mat<D>& l, double dt) {
  double w2 = 0.25 * (l(0, 1) - l(1, 0)) * (l(0, 1) - l(1, 0));
  if constexpr (D == 3)
    w2 += 0.25 *
          ((l(1, 2) - l(2, 1)) * (l(1, 2) - l(2, 1)) + (l(2, 0) - l(0, 2)) * (l(2, 0) - l(0, 2)));
  const double k2 = w2 * 0.25 * dt * dt;  // |k|², k = ½WΔt
  return detail::cayley_rotated<D>(old, l, 0.5 * dt / (1.0 + std::sqrt(1.0 + k2)));
}

namespace detail {
/// σ ← Q σ Qᵀ with Q the Cayley transform (I − K)⁻¹(I + K) of K = W s (W = skew(l)).
template <int D>
voigt cayley_rotated(const voigt& old, const mat<D>& l, double s) {
  using namespace voigt_slot;
  voigt stress;
  const double a = 0.5 * (l(0, 1) - l(1, 0));  // W_xy
  if constexpr (D == 2) {
    const double h = a * s, d = 1.0 / (1.0 + h * h);
    const double c1 = (1.0 - h * h) * d, s1 = 2.0 * h * d;    // cos φ, sin φ
    const double c2 = c1 * c1 - s1 * s1, s2 = 2.0 * s1 * c1;  // cos 2φ, sin 2φ
    const double mean = 0.5 * (old[xx] + old[yy]), half = 0.5 * (old[xx] - old[yy]);
    const double turned = half * c2 + old[xy] * s2;
    stress[xx] = mean + turned;
    stress[yy] = mean - turned;
    stress[zz] = old[zz];
    stress[xy] = old[xy] * c2 - half * s2;
    stress[zx] = old[zx] * c1 + old[yz] * s1;
    stress[yz] = old[yz] * c1 - old[zx] * s1;
  } else {
    const double b = 0.5 * (l(1, 2) - l(2, 1));  // W_yz
    const double c = 0.5 * (l(2, 0) - l(0, 2));  // W_zx
    // K = ½WΔt is skew, K³ = −|k|²K with k its axial vector, so the Cayley transform has the
    // closed form Q = (I − K)⁻¹(I + K) = I + 2(K + K²)/(1 + |k|²).
    // K = [[0, a, −c], [−a, 0, b], [c, −b, 0]] ½Δt has the axial vector k = −(b, c, a) ½Δt,
    // and K² = k kᵀ − |k|² I.
    const double h = s, kx = -b * h, ky = -c * h, kz = -a * h;
    const double k2 = kx * kx + ky * ky + kz * kz, f = 2.0 / (1.0 + k2);
    Eigen::Matrix3d q;
    q << 1.0 + f * (kx * kx - k2), f * (a * h + kx * ky), f * (-c * h + kx * kz),
        f * (-a * h + ky * kx), 1.0 + f * (ky * ky - k2), f * (b * h + ky * kz),
        f * (c * h + kz * kx), f * (-b * h + kz * ky), 1.0 + f * (kz * kz - k2);
    Eigen::Matrix3d sigma;
    sigma << old[xx], old[xy], old[zx], old[xy], old[yy], old[yz], old[zx], old[yz], old[zz];
    const Eigen::Matrix3d r = q * sigma * q.transpose();
    stress[xx] = r(0, 0);
    stress[yy] = r(1, 1);
    stress[zz] = r(2, 2);
    stress[xy] = 0.5 * (r(0, 1) + r(1, 0));
    stress[yz] = 0.5 * (r(1, 2) + r(2, 1));
    stress[zx] = 0.5 * (r(2, 0) + r(0, 2));
  }
  return stress;
}
}  // namespace detail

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

/// Strain energy V ½ σ:C⁻¹:σ of an element at x^{n+½}, where the half-step velocities v^{n+½} and
/// the midpoint potential belong: the stored stress belongs to x^n (it was updated with v^{n−½}),
/// and half the elastic increment of the next step, from v^{n+½} on the positions x^{n+1} as the
/// step takes it, brings it to x^{n+½} (observe/energy_budget.hpp, and the preload bound of
/// replacement).
template <element E>
double midstep_strain_energy(const typename E::coordinates& x,
                             const std::array<vec<E::dim>, E::nodes>& v, const voigt& stress,
                             const elastic_moduli& moduli, double dt) {
  const mat<E::dim> l = midstep_velocity_gradient<E>(E::shape_gradients(x), v, dt);
  const voigt mid = stress + 0.5 * moduli.stress_increment(strain_increment<E::dim>(l, dt));
  return E::signed_measure(x) * moduli.complementary_energy_density(mid);
}

/// Lumped mass per node: each node takes an equal share ρV/n of the element's mass (FLAC3D's
/// diagonal mass matrix, docs/theory.md §2.2).
template <element E>
double lumped_node_mass(double density, double volume) {
  return density * volume / E::nodes;
}

}  // namespace bpcm
