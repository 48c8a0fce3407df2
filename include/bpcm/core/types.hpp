#pragma once
/// \file
/// Scalar and index types shared by every module.

#include <cstdint>

namespace bpcm {

/// Index of a node, element, particle or contact in its store (contiguous, 0-based).
using index = std::int32_t;

/// Marks "no entity" in an index slot.
inline constexpr index no_index = -1;

}  // namespace bpcm
