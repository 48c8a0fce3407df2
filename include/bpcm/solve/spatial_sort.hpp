#pragma once
/// \file
/// Spatial sorting of the particle store (memory locality): particles close in space are put
/// close in memory, in Morton (Z-curve) order of grid cells about one particle diameter wide,
/// so that the contact kernels read neighbours from the same cache lines. A flowing or
/// generated (shuffled) packing loses its order; re-sorting now and then restores it
/// (solve/dem_system.hpp does it at Verlet rebuilds).
///
/// Renumbering swaps the bodies of some particle pairs (a < b must hold in the new numbers), so
/// the contact state must be mirrored: through the law's own `mirror<D>(state&)`
/// (contact_law_traits::mirrorable, law/traits.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/morton.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/particle/particle_store.hpp"

namespace bpcm {

/// How the state of a contact changes when its two bodies swap roles (body 1 ↔ body 2): the
/// normal and the relative displacement change sign, so every vector held "on body 2" or "of
/// body 2 relative to body 1" does too; scalars stay. The law says how, by its
/// `mirror<D>(state&)` (contact_law_traits::mirrorable); `available` is false for a law that
/// says nothing, and sorting is then refused.
template <class Law>
struct contact_state_mirror {
  template <int D>
  static constexpr bool available = contact_law_traits<Law, D>::mirrorable;
  template <int D>
  static void apply(typename Law::template state<D>& s) {
    Law::template mirror<D>(s);
  }
};

namespace detail {
template <class T>
void permute(std::vector<T>& v, std::span<const index> order, std::vector<T>& scratch) {
  scratch.resize(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) scratch[i] = v[static_cast<std::size_t>(order[i])];
  v.swap(scratch);
}
}  // namespace detail

/// Reorders every array of the store: particle `order[i]` becomes particle i.
template <int D>
void permute_particles(particle_store<D>& ps, std::span<const index> order) {
  // Eleven arrays; a new field of particle_store must be permuted here too.
  static_assert(sizeof(particle_store<D>) == 11 * sizeof(std::vector<double>),
                "permute_particles: particle_store changed, permute its new arrays");
  require(order.size() == static_cast<std::size_t>(ps.size()), "permute_particles: order has ",
          order.size(), " entries for ", ps.size(), " particles");
  {
    std::vector<vec<D>> s;
    detail::permute(ps.x, order, s);
    detail::permute(ps.v, order, s);
    detail::permute(ps.f, order, s);
  }
  {
    std::vector<rotation<D>> s;
    detail::permute(ps.q, order, s);
  }
  {
    std::vector<angular<D>> s;
    detail::permute(ps.w, order, s);
    detail::permute(ps.torque, order, s);
  }
  {
    std::vector<double> s;
    detail::permute(ps.r, order, s);
    detail::permute(ps.m, order, s);
    detail::permute(ps.inertia, order, s);
  }
  {
    std::vector<int> s;
    detail::permute(ps.material, order, s);
  }
  {
    std::vector<std::uint8_t> s;
    detail::permute(ps.fixed, order, s);
  }
}

}  // namespace bpcm
