#pragma once
/// \file
/// Boundary-condition helpers on block nodes: select nodes by position, fix or prescribe their
/// velocity (clamped supports, rollers, loading platens), and read back the reaction of a set of
/// prescribed nodes.

#include <vector>

#include "bpcm/block/node_store.hpp"

namespace bpcm {

/// Indices of the nodes whose reference position satisfies `where(x0)`.
template <int D, class Predicate>
std::vector<index> select_nodes(const node_store<D>& n, Predicate where) {
  std::vector<index> out;
  for (index i = 0; i < n.size(); ++i)
    if (where(n.x0[i])) out.push_back(i);
  return out;
}

/// Prescribes component k of every listed node to `velocity` (0: a roller on that axis).
template <int D>
void prescribe_component(node_store<D>& n, const std::vector<index>& ids, int k, double velocity) {
  for (index i : ids) n.prescribe_component(i, k, velocity);
}

/// Clamps every listed node (all components at zero velocity).
template <int D>
void fix_nodes(node_store<D>& n, const std::vector<index>& ids) {
  for (index i : ids) n.prescribe(i);
}

/// Sum of component k of the nodal forces on the listed nodes, as accumulated by the last force
/// computation. On nodes whose velocity is prescribed this is what the body pushes against its
/// support with; the support's reaction is its negative.
template <int D>
double force_sum(const node_store<D>& n, const std::vector<index>& ids, int k) {
  double s = 0.0;
  for (index i : ids) s += n.f[i][k];
  return s;
}

}  // namespace bpcm
