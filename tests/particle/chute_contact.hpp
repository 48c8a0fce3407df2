#pragma once
// The Hooke contact of the chute race (bench/peers): k_n 2e5, k_t = 2/7 k_n, normal damping 50,
// no tangential damping, friction 0.5, shared by the periodic-layer tests of this folder.
#include <bpcm/law/linear_spring_dashpot.hpp>

namespace bpcm::test {
inline const linear_spring_dashpot::params hooke(2.0e5, 2.0 / 7.0 * 2.0e5, 50.0, 0.0, 0.5);
}  // namespace bpcm::test
