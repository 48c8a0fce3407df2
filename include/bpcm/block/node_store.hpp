#pragma once
/// \file
/// Block nodes as a struct of arrays: the degrees of freedom that elements, particle–block
/// contacts and block–block contacts all act on. Elements add internal forces, contacts add
/// contact forces (through the node weights of the narrow phase), and the integrator advances the
/// nodes that are free.

#include <cstdint>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

template <int D>
struct node_store {
  static constexpr int dim = D;
  std::vector<vec<D>> x;             ///< current position
  std::vector<vec<D>> x0;            ///< reference (initial) position, for displacements
  std::vector<vec<D>> v;             ///< velocity (leap-frog: at the half step)
  std::vector<vec<D>> f;             ///< force accumulated in the current step
  std::vector<double> m;             ///< lumped mass (sum of element contributions)
  std::vector<std::uint8_t> fixed;   ///< bit k set: component k has a prescribed velocity
  std::vector<vec<D>> v_prescribed;  ///< the prescribed velocity of the fixed components

  index size() const { return static_cast<index>(x.size()); }

  /// Appends a free node at rest; returns its index.
  index add(const vec<D>& position) {
    require(position.allFinite(), "node ", size(), " has a non-finite position (",
            position.transpose(), ")");
    x.push_back(position);
    x0.push_back(position);
    v.push_back(vec<D>::Zero());
    f.push_back(vec<D>::Zero());
    m.push_back(0.0);
    fixed.push_back(0);
    v_prescribed.push_back(vec<D>::Zero());
    return size() - 1;
  }

  /// Fixes every component of node i at velocity `velocity` (zero: clamped).
  void prescribe(index i, const vec<D>& velocity = vec<D>::Zero()) {
    fixed[i] = static_cast<std::uint8_t>((1u << D) - 1u);
    v_prescribed[i] = velocity;
    v[i] = velocity;
  }

  /// Fixes component k of node i at velocity `value` (a roller or a loading platen).
  void prescribe_component(index i, int k, double value) {
    require(k >= 0 && k < D, "node ", i, ": component ", k, " does not exist in ", D, "D");
    fixed[i] = static_cast<std::uint8_t>(fixed[i] | (1u << k));
    v_prescribed[i][k] = value;
    v[i][k] = value;
  }

  bool is_fixed(index i, int k) const { return (fixed[i] >> k) & 1u; }
  bool fully_fixed(index i) const { return fixed[i] == (1u << D) - 1u; }

  void clear_forces() {
    for (auto& fi : f) fi.setZero();
  }
};

}  // namespace bpcm
