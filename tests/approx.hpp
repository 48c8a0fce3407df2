#pragma once
// Relative floating-point comparison for the tests. doctest::Approx(x).epsilon(e) accepts
// |a − x| < e·(1 + max(|a|, |x|)): an absolute tolerance for quantities much smaller than one
// (a time step, an overlap), which would let a wrong result pass. rel(x).epsilon(e) drops the
// "1 +": the tolerance is e·max(|a|, |x|) whatever the magnitude. An expected zero keeps the
// absolute form (a relative tolerance of zero would demand an exact zero).
#include <doctest/doctest.h>

namespace bpcm::test {
inline doctest::Approx rel(double value) {
  return doctest::Approx(value).scale(value == 0.0 ? 1.0 : 0.0);
}
}  // namespace bpcm::test
