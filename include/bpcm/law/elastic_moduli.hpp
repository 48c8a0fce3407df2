#pragma once
/// \file
/// Isotropic elastic moduli shared by the block laws, and the incremental Hooke law of Eq. 11:
/// Δσ = 2G Δε + (K − 2G/3) Δθ δ, with Δθ = tr Δε (Voigt-6, engineering shear).

#include <cmath>
#include <concepts>

#include "bpcm/core/error.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

struct elastic_moduli {
  double bulk = 0.0;   ///< K [Pa]
  double shear = 0.0;  ///< G [Pa]

  /// From Young's modulus E > 0 and Poisson's ratio ν ∈ (−1, 0.5).
  static elastic_moduli from_young_poisson(double youngs, double poisson) {
    require(std::isfinite(youngs) && youngs > 0.0,
            "elastic moduli: Young's modulus must be > 0, got ", youngs);
    require(std::isfinite(poisson) && poisson > -1.0 && poisson < 0.5,
            "elastic moduli: Poisson's ratio must be in (-1, 0.5), got ", poisson);
    return {youngs / (3.0 * (1.0 - 2.0 * poisson)), youngs / (2.0 * (1.0 + poisson))};
  }
  /// From the bulk modulus K > 0 and the shear modulus G > 0.
  static elastic_moduli from_bulk_shear(double bulk, double shear) {
    require(std::isfinite(bulk) && bulk > 0.0, "elastic moduli: bulk modulus must be > 0, got ",
            bulk);
    require(std::isfinite(shear) && shear > 0.0, "elastic moduli: shear modulus must be > 0, got ",
            shear);
    return {bulk, shear};
  }

  double alpha1() const { return bulk + 4.0 * shear / 3.0; }  ///< K + 4G/3 (P-wave modulus)
  double alpha2() const { return bulk - 2.0 * shear / 3.0; }  ///< K − 2G/3 (Lamé λ)

  /// Eq. 11 in increments. Normal slots: α1 Δεii + α2 (others); shear slots: G Δγ.
  voigt stress_increment(const voigt& de) const {
    const double a2_trace = alpha2() * (de[0] + de[1] + de[2]);
    voigt ds;
    ds << a2_trace + 2.0 * shear * de[0], a2_trace + 2.0 * shear * de[1],
        a2_trace + 2.0 * shear * de[2], shear * de[3], shear * de[4], shear * de[5];
    return ds;
  }

  /// Elastic (complementary) energy density ½ σ : C⁻¹ : σ = ½ (p²/K + s:s / 2G), s the deviator
  /// (Voigt shear slots counted twice).
  double complementary_energy_density(const voigt& s) const {
    const double p = (s[0] + s[1] + s[2]) / 3.0;
    const double d0 = s[0] - p, d1 = s[1] - p, d2 = s[2] - p;
    const double ss = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
    return 0.5 * (p * p / bulk + ss / (2.0 * shear));
  }
};

}  // namespace bpcm
