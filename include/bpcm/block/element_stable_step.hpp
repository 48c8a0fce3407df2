#pragma once
/// \file
/// The stable step of one lumped-mass simplex, a bound that holds for every shape
/// (docs/theory.md §2.3).
///
/// With nodal masses ρV/n and stiffness V Bᵀ C B, a nodal displacement U (D × n, columns u_i)
/// has the gradient H = U Gᵀ (G the D × n shape gradients) and the Rayleigh quotient
///   ω² = (n/ρ) H:C:H / |U|².
/// Two bounds make it a number: |H|² ≤ λ_max(G Gᵀ) |U|² (the spread of the gradients), and
/// H:C:H ≤ κ |H|² with κ = max(α1 + (D−1)α2, α1 − α2) the largest eigenvalue of isotropic
/// elasticity on D-dimensional strains (α1 = K + 4G/3, α2 = K − 2G/3): the dilatation
/// H ∝ I reaches the first, a traceless shear the second. So
///   ω_max² ≤ n κ λ_max(G Gᵀ)/ρ,
/// with equality for the regular triangle and tetrahedron, whose breathing mode u_i ∝ ∇N_i
/// meets both bounds. The assembled mesh has no higher frequency than its stiffest element
/// (the element eigenvalue inequality of lumped-mass meshes), so the minimum over elements
/// bounds the mesh.
///
/// The Courant estimate h_min/c_p exceeds this limit: by 1.22× on the regular triangle and
/// 1.49× on the regular tetrahedron (ν = 0.25), where it exceeds the measured instability
/// limit by the same factors.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "bpcm/block/element_kinematics.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

/// λ_max(G Gᵀ) = λ_max(Σ_i ∇N_i ∇N_iᵀ) [1/m²].
template <element E>
double gradient_spread(const shape_gradient_matrix<E>& g) {
  const mat<E::dim> s = g * g.transpose();
  Eigen::SelfAdjointEigenSolver<mat<E::dim>> eig;
  eig.computeDirect(s, Eigen::EigenvaluesOnly);
  return eig.eigenvalues().maxCoeff();
}

/// κ, the largest eigenvalue of the elasticity tensor on D-dimensional strains, from the
/// P-wave modulus M = K + 4G/3 and the bulk modulus K: D = 3 gives 3K, D = 2 (plane strain)
/// (M + 3K)/2, and a negative Poisson's ratio 2G.
template <int D>
double stiffest_modulus(double p_wave, double bulk) {
  const double lame = 0.5 * (3.0 * bulk - p_wave);  // α2 = K − 2G/3, with 2G/3 = (M − K)/2
  return std::max(p_wave + (D - 1) * lame, p_wave - lame);
}

/// κ of a block law: from its bulk modulus where it states one (`L::bulk_modulus(p)`,
/// block_law_traits::bulk_modulus), else the bound D·M, which holds for any law whose largest
/// uniaxial-strain modulus is M.
template <int D, block_law L>
double stiffest_modulus(const typename L::params& p) {
  if constexpr (block_law_traits<L>::bulk_modulus)
    return stiffest_modulus<D>(L::p_wave_modulus(p), L::bulk_modulus(p));
  else
    return D * L::p_wave_modulus(p);
}

/// The leap-frog limit of an oscillator with ω² and a damping rate c (c = 2ζω) taken from the
/// lagged velocity: Δt ≤ 2/(√(ω² + c²/4) + c/2) = (2/ω)(√(1 + ζ²) − ζ). It falls as either
/// grows, so bounds on ω and c bound the step.
inline double leapfrog_limit(double omega_sq, double damping_rate) {
  const double half_c = 0.5 * damping_rate;
  const double denom = std::sqrt(omega_sq + half_c * half_c) + half_c;
  return denom > 0.0 ? 2.0 / denom : std::numeric_limits<double>::infinity();
}

/// The stable step of one element with gradients g, stiffest modulus κ, density ρ and, for the
/// element viscosity σ_v = β M ε̇ (block/element_damping.hpp), the viscous modulus βM: its
/// damping rate is bounded as the stiffness is, by n βM λ_max(G Gᵀ)/ρ.
template <element E>
double element_stable_step(const shape_gradient_matrix<E>& g, double stiffest, double density,
                           double viscous_modulus = 0.0) {
  const double scale = E::nodes * gradient_spread<E>(g) / density;
  return leapfrog_limit(scale * stiffest, scale * viscous_modulus);
}

}  // namespace bpcm
