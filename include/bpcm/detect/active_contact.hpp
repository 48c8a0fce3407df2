#pragma once
/// \file
/// The contact record both drivers and the coupling share: one contact found by a detection,
/// with its key into the contact history (law/contact_history.hpp), its geometry and, for a
/// particle–block contact, the block nodes and weights its force is spread over.

#include <array>

#include "bpcm/core/types.hpp"
#include "bpcm/law/contact_history.hpp"

namespace bpcm {

/// A contact found by the last detection, in key order (aligned with the contact history).
template <int D>
struct active_contact {
  contact_key key;
  vec<D> normal;  ///< body 1 → body 2 (block → particle; particle a → particle b)
  vec<D> point;
  double overlap;
  std::array<index, 3> nodes{no_index, no_index, no_index};  ///< block nodes (particle–block)
  std::array<double, 3> weights{0.0, 0.0, 0.0};
  int node_count = 0;
  vec<D> shift = vec<D>::Zero();  ///< periodic image offset of particle b (pairs)
  index facet = no_index;         ///< the block facet touched (particle–block)
};

}  // namespace bpcm
