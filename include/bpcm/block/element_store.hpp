#pragma once
/// \file
/// Block elements as a struct of arrays: connectivity, stress (Voigt-6, tension positive), law
/// state, alive flag, owning body and reference volume. One store per (element, law) pair; the
/// material parameters live with the body (body.hpp), so an element carries only what changes.

#include <array>
#include <cstdint>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

template <element E, block_law L>
struct element_store {
  static constexpr int dim = E::dim;
  using connectivity = std::array<index, E::nodes>;

  std::vector<connectivity> nodes;       ///< node indices into the node_store, positively oriented
  std::vector<voigt> stress;             ///< Cauchy stress [xx, yy, zz, yz, zx, xy]
  std::vector<typename L::state> state;  ///< law state (plastic strains, current c and σt, ...)
  std::vector<std::uint8_t> alive;       ///< 0 once the element is deleted (replacement)
  std::vector<index> body;               ///< owning body (its material)
  std::vector<double> volume0;           ///< reference area (2D, per unit thickness) or volume

  index size() const { return static_cast<index>(nodes.size()); }

  index add(const connectivity& c, index owner, double volume, const typename L::state& s) {
    nodes.push_back(c);
    stress.push_back(voigt::Zero());
    state.push_back(s);
    alive.push_back(1);
    body.push_back(owner);
    volume0.push_back(volume);
    return size() - 1;
  }
};

}  // namespace bpcm
