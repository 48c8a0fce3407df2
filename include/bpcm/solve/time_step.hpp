#pragma once
/// \file
/// Stable time step of the particle system (docs/theory.md §2.3). Each contact is a spring k
/// between two bodies; the largest eigenvalue of M^{-½} K M^{-½} is bounded (Gershgorin) by
///
///   λ_i = Σ_contacts k (1/m_i + 1/√(m_i m_j))      (the second term is 0 against a block)
///
/// for the normal springs, and by the same sum times (1 + m r²/I) for the tangential springs when
/// particles rotate (a tangential spring at lever arm r also turns the body: 3k/m for a disc,
/// 3.5k/m for a sphere). The central-difference limit is Δt_crit = 2/√(max λ); for a single
/// contact against a wall this is exactly 2√(m/k).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"

namespace bpcm {

/// Accumulates per-particle bounds λ_i and reports Δt_crit.
class stable_step_bound {
 public:
  explicit stable_step_bound(std::size_t particles) : lambda_(particles, 0.0) {}

  /// A spring `k` on particle i (mass m_i, inertia factor r²m/I = `lever`) against a partner of
  /// mass m_j (infinity for a block or a prescribed body).
  void add(std::size_t i, double m_i, double m_j, double k, double lever = 0.0) {
    const double coupling = std::isfinite(m_j) ? 1.0 / std::sqrt(m_i * m_j) : 0.0;
    lambda_[i] += (1.0 + lever) * k * (1.0 / m_i + coupling);
  }

  /// Makes λ_i at least that of one spring `k` against a block (a contact that may form).
  void at_least(std::size_t i, double m_i, double k, double lever = 0.0) {
    lambda_[i] = std::max(lambda_[i], (1.0 + lever) * k / m_i);
  }

  /// 2/√(max λ); infinity when nothing is loaded by a spring.
  double critical() const {
    double l = 0.0;
    for (double v : lambda_) l = std::max(l, v);
    return l > 0.0 ? 2.0 / std::sqrt(l) : std::numeric_limits<double>::infinity();
  }

 private:
  std::vector<double> lambda_;
};

}  // namespace bpcm
