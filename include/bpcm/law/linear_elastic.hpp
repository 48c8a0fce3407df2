#pragma once
/// \file
/// The linear elastic block law (Eq. 11), a model of `bpcm::block_law`. It never fails, so its
/// cohesion and tensile strength are infinite and it never triggers replacement.

#include <limits>

#include "bpcm/law/elastic_moduli.hpp"

namespace bpcm {

struct linear_elastic {
  struct params {
    elastic_moduli elastic;
  };
  struct state {};

  static state initial_state(const params&) { return {}; }
  static void update(const params& p, state&, voigt& stress, const voigt& strain_increment) {
    stress += p.elastic.stress_increment(strain_increment);
  }
  static double cohesion(const params&, const state&) {
    return std::numeric_limits<double>::infinity();
  }
  static double tensile_strength(const params&, const state&) {
    return std::numeric_limits<double>::infinity();
  }
  static double p_wave_modulus(const params& p) { return p.elastic.alpha1(); }
  static double bulk_modulus(const params& p) { return p.elastic.bulk; }
  static const elastic_moduli& moduli(const params& p) { return p.elastic; }
};

}  // namespace bpcm
