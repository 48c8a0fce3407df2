#pragma once
/// \file
/// The particle-pair force kernel: one call puts every particle's weight and the forces and
/// torques of all its touching candidate pairs on it (paper Eqs. 15–21 through the contact law).
/// It is a free function over a candidate list (solve/pair_contact_list.hpp) so that
/// solve/particle_phase.hpp (which both drivers use) and the benchmarks call the same code.
///
/// The particles are taken chunk by chunk (the list's chunks, threads share them out): a pair
/// within one chunk is added to both particles as it is found; a pair across chunks adds to a
/// at once and leaves b's share in its slot, which b gathers after all chunks in candidate
/// order. Every particle's sum thus has an order fixed by the touching pairs and the chunk size
/// alone. Laws with a batched form (law/contact_batch.hpp) run in SIMD lanes; bonding laws, and
/// contacts a driver screens, take the scalar path.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/law/contact_batch.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/pair_contact_list.hpp"

namespace bpcm {

/// A driver's hook on the contacts of a step: it sees every touching contact before the law,
/// and may change its state (the coupled model starts stale fresh contacts unloaded). This
/// one does nothing, and lets the kernel take its batched path.
struct no_contact_screen {
  static constexpr bool active = false;
  template <class State>
  void pair(index, index, double, State&) const {}
  template <class State>
  void block(index, index, double, State&) const {}
};

/// Work space of the kernel, kept between calls.
template <int D>
struct pair_kernel_scratch {
  using packed_ball = Eigen::Matrix<double, D + 1, 1>;
  std::vector<packed_ball> centre_radius;  ///< x and r of every particle, packed
};

/// The geometry of a particle pair in contact (particle_particle of
/// geometry/narrow_phase.hpp, with the same arithmetic).
template <int D>
struct pair_geometry {
  vec<D> normal;  ///< a → b
  vec<D> point;
  double overlap;
};

namespace pair_kernel_detail {

template <int D>
[[noreturn, gnu::noinline, gnu::cold]] void coincident(const vec<D>* x, index a, index b) {
  fail("particles ", a, " and ", b, " have coincident centres at (", x[a].transpose(), ")");
}

/// Narrow phase of candidate e at positions `x`: false when the two are farther apart than
/// the contact reach, unless `held` (an intact bond holds them at any distance).
template <int D, class State>
bool pair_contact(const pair_contact_list<D, State>& pairs, const periodic_image_table<D>& images,
                  const vec<D>* x, const double* r, std::size_t e, bool held, double tol,
                  pair_geometry<D>& g) {
  const index a = pairs.a[e], b = pairs.b[e];
  const vec<D> xa = x[a];
  const vec<D> d = (x[b] + images.shift[pairs.image[e]]) - xa;
  const double dist2 = d.squaredNorm();
  const double ra = r[a], rb = r[b];
  const double reach = ra + rb + tol;
  if (!held && dist2 > reach * reach) return false;
  const double dist = std::sqrt(dist2);
  if (!held && !(dist <= reach)) return false;
  if (!(dist > 0.0)) coincident<D>(x, a, b);
  g.normal = d * (1.0 / dist);  // one division instead of D
  const double gap = dist - ra - rb;
  g.point = xa + (ra + 0.5 * gap) * g.normal;
  g.overlap = -gap;
  return true;
}

/// A candidate that left contact: its state restarts fresh (a vanished contact's state is
/// dropped), its force and torque slots read zero.
template <int D, class State>
void leave_contact(pair_contact_list<D, State>& pairs, std::size_t e) {
  pairs.active[e] = 0;
  pairs.state[e] = State{};
  pairs.force[e] = contact_force<D>{};
  if (pairs.cross(e)) pairs.shares[static_cast<std::size_t>(pairs.slot[e])] = {};
}

}  // namespace pair_kernel_detail

/// Candidates are processed in blocks: a branch-free pass marks the ones in contact and
/// lists them, then the force pass runs over that list only (no unpredictable in/out branch
/// per candidate), while the block's data are still in cache.
inline constexpr std::size_t pair_kernel_block = 128;
/// Laws with a batched form (law/contact_batch.hpp) run the force pass in SIMD lanes; bonds
/// (which hold pairs beyond contact) and screened contacts take the scalar path.
template <class Law, int D, class Screen>
inline constexpr bool pair_kernel_batched =
    contact_law_traits<Law, D>::batched && !contact_law_traits<Law, D>::bondable && !Screen::active;

/// The force kernel over all candidates, chunk by chunk: every thread adds the forces of its
/// chunks' pairs to the particles of those chunks as it finds them, then every particle
/// gathers the pairs that reached it across a chunk boundary. Flattened: the law and the
/// vector algebra inline into one loop body.
template <class Law, int D, class Damp, class Screen = no_contact_screen>
BPCM_FLATTEN void pair_kernel(pair_contact_list<D, typename Law::template state<D>>& pairs,
                              particle_store<D>& ps,
                              const contact_table<typename Law::params>& table,
                              const periodic_image_table<D>& images, const vec<D>& gravity,
                              double dt, double tol, const Damp& damp, const Screen& screen,
                              pair_kernel_scratch<D>& scratch) {
  using params = typename Law::params;
  using packed_ball = typename pair_kernel_scratch<D>::packed_ball;
  constexpr bool bonding = contact_law_traits<Law, D>::bondable;
  using namespace pair_kernel_detail;
  const index np = ps.size();
  [[maybe_unused]] const std::size_t ne = pairs.size();  // without OpenMP: unused
  const vec<D>* x = ps.x.data();
  const double* r = ps.r.data();
  const index* pa = pairs.a.data();
  const index* pb = pairs.b.data();
  const std::uint8_t* image = pairs.image.data();
  std::uint8_t* active = pairs.active.data();
  // One material with its parameters set: no table look-up per contact.
  const params* only = table.only_material();
  if (only && !std::all_of(ps.material.begin(), ps.material.end(), [](int m) { return m == 0; }))
    only = nullptr;
  BPCM_PARALLEL_FOR(np)
  for (index q = 0; q < np; ++q) {
    ps.f[q] = ps.fixed[q] ? vec<D>::Zero() : (ps.m[q] * gravity).eval();
    ps.torque[q] = dimension<D>::zero_angular();
  }
  // The batched pass reads centre and radius of both particles of every candidate: one
  // packed record per particle (one cache line instead of two), copied once per step.
  if constexpr (pair_kernel_batched<Law, D, Screen>) {
    scratch.centre_radius.resize(static_cast<std::size_t>(np));
    BPCM_PARALLEL_FOR(np)
    for (index q = 0; q < np; ++q) {
      scratch.centre_radius[static_cast<std::size_t>(q)].template head<D>() = x[q];
      scratch.centre_radius[static_cast<std::size_t>(q)][D] = r[q];
    }
  }
  const packed_ball* cr = scratch.centre_radius.data();
  const auto chunks = static_cast<std::ptrdiff_t>(pairs.chunk_begin.size()) - 1;
  BPCM_PARALLEL_FOR_DYNAMIC(static_cast<std::ptrdiff_t>(ne))
  for (std::ptrdiff_t c = 0; c < chunks; ++c)
    for (std::size_t lo = pairs.chunk_begin[static_cast<std::size_t>(c)],
                     end = pairs.chunk_begin[static_cast<std::size_t>(c) + 1];
         lo < end; lo += pair_kernel_block) {
      const std::size_t hi = std::min(end, lo + pair_kernel_block);
      std::array<std::uint32_t, pair_kernel_block> hit;
      std::size_t hits = 0;
      if constexpr (pair_kernel_batched<Law, D, Screen>) {
        pair_batch<D, pair_kernel_block> batch;
        typename Law::template lanes<D, pair_kernel_block> law;
        // In contact or not, for the whole block first: no store depends on an earlier
        // candidate's outcome, so the loads of successive candidates overlap. Then the hits
        // are listed (a chain of cheap additions only).
        std::array<std::uint8_t, pair_kernel_block> touch;
        for (std::size_t e = lo; e < hi; ++e) {
          const index a = pa[e], b = pb[e];
          const vec<D> d =
              (cr[b].template head<D>() + images.shift[image[e]]) - cr[a].template head<D>();
          const double reach = cr[a][D] + cr[b][D] + tol;
          touch[e - lo] = d.squaredNorm() <= reach * reach;
        }
        for (std::size_t e = lo; e < hi; ++e) {
          const std::uint8_t t = touch[e - lo];
          hit[hits] = static_cast<std::uint32_t>(e);
          hits += t;
          if (active[e] && !t) leave_contact(pairs, e);  // rare: a contact opened
          active[e] = t;
        }
        batch.size = hits;
        batch.dt = dt;
        for (std::size_t j = 0; j < hits; ++j) {
          const std::size_t e = hit[j];
          const index a = pa[e], b = pb[e];
          const params& p = only ? *only : table.at(ps.material[a], ps.material[b]);
          const vec<D> d =
              (cr[b].template head<D>() + images.shift[image[e]]) - cr[a].template head<D>();
          if (!(d.squaredNorm() > 0.0)) coincident<D>(x, a, b);
          for (int k = 0; k < D; ++k) {
            batch.d[k][j] = d[k];
            batch.dv[k][j] = ps.v[b][k] - ps.v[a][k];
          }
          if constexpr (D == 2) {
            batch.wa[0][j] = ps.w[a];
            batch.wb[0][j] = ps.w[b];
          } else {
            for (int k = 0; k < 3; ++k) {
              batch.wa[k][j] = ps.w[a][k];
              batch.wb[k][j] = ps.w[b][k];
            }
          }
          batch.ra[j] = cr[a][D];
          batch.rb[j] = cr[b][D];
          batch.mass[j] = pairs.reduced_mass[e];
          batch.cn[j] = 0.0;
          if constexpr (contact_damping_policy<Damp>) {
            contact_kinematics<D> kin;
            kin.radius_1 = r[a];
            kin.radius_2 = r[b];
            kin.reduced_mass = batch.mass[j];
            batch.cn[j] =
                damp.normal_dashpot(Law::template stiffness<D>(p, kin).normal, batch.mass[j], dt);
          }
          // The law's own dashpot of the pair's restitution (the lanes take one cn): the scalar
          // force() adds it itself. Zero for e = 1, which then leaves cn as it was.
          if constexpr (contact_law_traits<Law, D>::restitution_dashpot) {
            contact_kinematics<D> kin;
            kin.radius_1 = r[a];
            kin.radius_2 = r[b];
            kin.reduced_mass = batch.mass[j];
            kin.dt = dt;
            const double own = Law::template restitution_dashpot<D>(p, kin);
            if (own > 0.0) batch.cn[j] += own;
          }
          Law::template load<D>(law, j, p, pairs.state[e]);
        }
        evaluate_pair_batch<Law>(batch, law);
        // Candidates are sorted by a: the force and torque on a are summed in registers
        // over its run of pairs (nothing else touches a meanwhile, so the sum and its order
        // are those of adding them one by one to the store).
        index run = no_index;
        vec<D> fa = vec<D>::Zero();
        angular<D> ta_sum = dimension<D>::zero_angular();
        for (std::size_t j = 0; j < hits; ++j) {
          const std::size_t e = hit[j];
          const index a = pa[e], b = pb[e];
          if (a != run) {
            if (run != no_index) {
              ps.f[run] = fa;
              ps.torque[run] = ta_sum;
            }
            run = a;
            fa = ps.f[a];
            ta_sum = ps.torque[a];
          }
          // The force is taken from the lanes, not read back from the record just written
          // (a load from the upper half of a wide store stalls its forwarding).
          vec<D> force;
          for (int k = 0; k < D; ++k) force[k] = batch.force[k][j];
          contact_force<D>& f = pairs.force[e];
          Law::template store<D>(law, j, pairs.state[e], f);
          f.force = force;
          f.normal = batch.normal_force[j];
          angular<D> ta, tb;
          if constexpr (D == 2) {
            ta = batch.torque_a[0][j];
            tb = batch.torque_b[0][j];
          } else {
            for (int k = 0; k < 3; ++k) {
              ta[k] = batch.torque_a[k][j];
              tb[k] = batch.torque_b[k][j];
            }
          }
          if (pairs.cross(e)) {
            pairs.shares[static_cast<std::size_t>(pairs.slot[e])] = {force, tb};
          } else {
            ps.f[b] += force;
            ps.torque[b] += tb;
          }
          fa += -force;
          ta_sum += ta;
        }
        if (run != no_index) {
          ps.f[run] = fa;
          ps.torque[run] = ta_sum;
        }
      } else {
        for (std::size_t e = lo; e < hi; ++e) {
          const index a = pa[e], b = pb[e];
          const vec<D> d = (x[b] + images.shift[image[e]]) - x[a];
          const double reach = r[a] + r[b] + tol;
          bool touch = d.squaredNorm() <= reach * reach;
          if constexpr (bonding) touch = touch || Law::template intact<D>(pairs.state[e]);
          hit[hits] = static_cast<std::uint32_t>(e);
          hits += touch;
          if (active[e] && !touch) leave_contact(pairs, e);  // rare: a contact opened
          active[e] = touch;
        }
        for (std::size_t j = 0; j < hits; ++j) {
          const std::size_t e = hit[j];
          bool held = false;
          if constexpr (bonding) held = Law::template intact<D>(pairs.state[e]);
          pair_geometry<D> g;
          if (!pair_contact(pairs, images, x, r, e, held, tol,
                            g)) {  // only at the rounding edge of the first test
            leave_contact(pairs, e);
            continue;
          }
          const index a = pa[e], b = pb[e];
          if constexpr (Screen::active) screen.pair(a, b, g.overlap, pairs.state[e]);
          const params& p = only ? *only : table.at(ps.material[a], ps.material[b]);
          const vec<D> ra = g.point - x[a];
          const vec<D> rb = g.point - (x[b] + images.shift[image[e]]);
          contact_kinematics<D> kin;
          kin.kind = contact_kind::particle_particle;
          kin.normal = g.normal;
          kin.overlap = g.overlap;
          kin.dt = dt;
          const vec<D> va = ps.v[a] + dimension<D>::spin_velocity(ps.w[a], ra);
          const vec<D> vb = ps.v[b] + dimension<D>::spin_velocity(ps.w[b], rb);
          kin.du = (vb - va) * dt;
          kin.rotation = (ps.w[b] - ps.w[a]) * dt;
          kin.radius_1 = r[a];
          kin.radius_2 = r[b];
          kin.reduced_mass = pairs.reduced_mass[e];
          if constexpr (contact_damping_policy<Damp>)
            kin.normal_dashpot = damp.normal_dashpot(Law::template stiffness<D>(p, kin).normal,
                                                     kin.reduced_mass, dt);
          const contact_force<D> f = Law::template force<D>(p, pairs.state[e], kin);
          pairs.force[e] = f;
          // The force at the contact point, and the law's couple (rolling resistance).
          const angular<D> ta = dimension<D>::torque(ra, (-f.force).eval()) - f.torque;
          const angular<D> tb = dimension<D>::torque(rb, f.force) + f.torque;
          if (pairs.cross(e)) {
            pairs.shares[static_cast<std::size_t>(pairs.slot[e])] = {f.force, tb};
          } else {
            ps.f[b] += f.force;
            ps.torque[b] += tb;
          }
          ps.f[a] += -f.force;
          ps.torque[a] += ta;
        }
      }
    }
  // The shares of pairs across chunks: every chunk adds its group's slots to its particles,
  // in candidate order; a candidate out of contact adds exact zeros (pair_contact_list::share).
  const auto* shares = pairs.shares.data();
  const index* target = pairs.share_target.data();
  BPCM_PARALLEL_FOR_DYNAMIC(static_cast<std::ptrdiff_t>(pairs.share_target.size()))
  for (std::ptrdiff_t c = 0; c < chunks; ++c)
    for (std::size_t k = pairs.share_begin[static_cast<std::size_t>(c)],
                     end = pairs.share_begin[static_cast<std::size_t>(c) + 1];
         k < end; ++k) {
      ps.f[target[k]] += shares[k].force;
      ps.torque[target[k]] += shares[k].torque;
    }
}

}  // namespace bpcm
