#pragma once
/// \file
/// The particle phase: everything a driver needs to put contact forces on particles, written
/// once for `dem_system` (particles against prescribed blocks) and `model<Config>` (particles
/// against deforming blocks). It owns the broad phase and its Verlet candidates, the per-candidate
/// pair states (solve/pair_contact_list.hpp), the particle–block contacts and their history, the
/// waiting bonds, the material-pair parameter table (law/contact_table.hpp) and the spring part of
/// the stable time step; the driver owns the stores and passes them in as a `particle_scene`.
///
/// One call of forces():
///   1. when the Verlet skin says so: broad phase (periodic images included), the candidate pair
///      list rebuilt with the contact states moved onto it by key; intact bonds stay candidates
///      at any distance. Particle–block contacts (one per particle and block cell, on the closest
///      feature) are found at x^n with their history;
///   2. gravity, then per candidate pair the narrow phase at x^n and, in contact, the kinematics
///      at the contact point with the half-step velocities v^{n−½}, ω^{n−½} (Eq. 15), the law
///      and the force on both particles; then the particle–block contacts, whose reactions go to
///      the block nodes.
///
/// Between rebuilds nothing keyed is touched: a candidate that leaves contact restarts its state
/// fresh, as a vanished contact does.
///
/// Threads and reproducibility: the particles are cut into chunks of `particles_per_chunk`
/// consecutive indices. A pair within one chunk is added to both particles by the chunk's thread
/// as it is found; a pair across chunks leaves b's share in its slot, which b gathers afterwards
/// in candidate order. The order of every particle's sum therefore depends only on which pairs
/// touch and on the chunk size, not on the thread count and not on the candidate list: a run is
/// bit-identical for any number of threads, any Verlet skin, and after a checkpoint/restart that
/// rebuilds the candidates from scratch (core/parallel.hpp).
///
/// Hooks: a driver that changes the geometry under the contacts (the coupled model's replacement)
/// passes a `Screen` to forces(); it sees every touching contact whose state has not started yet,
/// before the law, and may start it unloaded (solve/model.hpp). `visit_contacts` hands out the
/// contacts in key order with writable states (the Eq. 30 preload of generated particles).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/core/time_step.hpp"
#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/detect/active_contact.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/particle_block.hpp"
#include "bpcm/detect/particle_pair.hpp"
#include "bpcm/detect/periodic.hpp"
#include "bpcm/detect/verlet.hpp"
#include "bpcm/law/contact_batch.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/damping.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/pair_contact_list.hpp"
#include "bpcm/solve/pair_kernel.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/spatial_sort.hpp"

namespace bpcm {

/// What the particles meet: the particle store, the block nodes (their positions, half-step
/// velocities and masses; the reactions are added to their forces), the free block facets and the
/// contact material of every block cell. The driver owns them; the phase only reads and adds.
template <int D>
struct particle_scene {
  particle_store<D>& particles;
  node_store<D>& nodes;
  std::span<const facet<D>> facets;
  std::span<const int> cell_material;
};

template <int D, class Law, class BroadPhase>
requires contact_law<Law, D> && broad_phase<BroadPhase, D>
class particle_phase {
 public:
  using params = typename Law::params;
  using state = typename Law::template state<D>;
  static constexpr bool bonding = contact_law_traits<Law, D>::bondable;

  BroadPhase broad;
  double contact_tolerance = 0.0;  ///< paper Eq. 2
  /// Broad-phase candidates are reused until something moved more than half this skin
  /// (detect/verlet.hpp); 0 rebuilds them whenever anything moved.
  verlet_skin<D> skin{0.0};
  /// Periodic axes for particles (none by default); set before the first step.
  periodic_box<D> box;
  /// Work unit of the threads: consecutive particles per chunk (see the file comment). It
  /// does not depend on the thread count, so neither do the results; another value reorders
  /// some force sums (round-off only).
  std::size_t particles_per_chunk = 2048;
  /// When the store holds part of a larger scene (a rank's particles and their ghosts,
  /// mpi/distributed_dem.hpp): every particle's index in that scene, ascending. The chunks are
  /// then the larger scene's, so every force sum has the order it has there. Empty: the store
  /// is the whole scene.
  std::vector<index> scene_ids;
  /// With scene_ids: 1 for the particles that are only copies here (a rank's ghosts), whose
  /// pairs with each other are not detected (their forces are the owners' business). Empty: none.
  std::vector<std::uint8_t> ghost;
  /// Keep the reactions of the last particle–block force evaluation (block_reactions()), so that
  /// a decomposed run can add every rank's in the one-rank order.
  bool record_block_reactions = false;
  /// Record the node side of the particle–block contacts, their reactions (block_reactions())
  /// and their spring rates on the nodes (node_spring_rates()), instead of adding them: a
  /// decomposed coupled model adds every rank's in the one-rank order (mpi/distributed_model.hpp).
  bool defer_node_terms = false;

  explicit particle_phase(BroadPhase b = BroadPhase{}) : broad(b) {}

  // ---- parameters and bonds ----

  /// Contact parameters between materials a and b (symmetric).
  void set_contact(int a, int b, const params& p) { table_.set(a, b, p); }
  const params& contact_params(int a, int b) const { return table_.at(a, b); }
  const contact_table<params>& table() const { return table_; }
  contact_table<params>& table() { return table_; }

  /// Bonds particles a and b with the initial strengths of their contact parameters; the bond
  /// holds them together (tension up to T·A_eq, Eq. 19) until it breaks, even across a gap. It
  /// waits for the next rebuild, which makes it a candidate.
  void bond(const particle_store<D>& particles, index a, index b) requires bonding {
    require(a >= 0 && b >= 0 && a < particles.size() && b < particles.size() && a != b,
            "bond: bad particle pair (", a, ", ", b, ") for ", particles.size(), " particles");
    if (a > b) std::swap(a, b);
    const params& p = contact_params(particles.material[a], particles.material[b]);
    waiting_.insert({a, b, contact_kind::particle_particle}, Law::template bonded_state<D>(p));
    invalidate();
  }

  /// Bonds particle p to block cell `cell`, whose contact material is `cell_material`, with the
  /// initial strengths of their contact parameters. Like a pair bond it holds across a gap: the
  /// contact is evaluated on the cell's closest free facet at every detection, found or not by
  /// the narrow phase, until Eq. 19 or Eq. 20 breaks it (or the cell is replaced). It starts
  /// stress-free where it is first evaluated.
  void bond_to_block(const particle_store<D>& particles, index p, index cell,
                     int cell_material) requires bonding {
    require(p >= 0 && p < particles.size(), "bond_to_block: particle ", p, " out of range for ",
            particles.size(), " particles");
    require(cell >= 0, "bond_to_block: bad block cell ", cell);
    const params& prm = contact_params(particles.material[p], cell_material);
    block_history_.insert({p, cell, contact_kind::particle_block},
                          Law::template bonded_state<D>(prm));
    invalidate();
  }

  /// The candidates and the particle–block contacts must be found again (particles, facets or
  /// radii changed, a checkpoint was read).
  void invalidate() {
    skin.invalidate();
    detected_ = false;
    ++version_;
  }

  /// Puts the states of a contact history (a checkpoint's) back: pairs wait for the next
  /// rebuild as bonds do, particle–block contacts go to their keyed history.
  void restore(const contact_history<state>& h) {
    std::vector<contact_key> pair_keys, block_keys;
    std::vector<state> pair_states, block_states;
    for (index i = 0; i < h.size(); ++i) {
      const contact_key& k = h.keys()[static_cast<std::size_t>(i)];
      const bool pair = k.kind == contact_kind::particle_particle;
      (pair ? pair_keys : block_keys).push_back(k);
      (pair ? pair_states : block_states).push_back(h.state(i));
    }
    waiting_ = contact_history<state>::of(pair_keys, pair_states);
    block_history_ = contact_history<state>::of(block_keys, block_states);
    pairs_ = {};
    block_contacts_.clear();
    invalidate();
  }

  // ---- one step ----

  /// Contacts at the current positions without forces: which candidates touch, and the
  /// particle–block contacts (before a time-step estimate, or before visit_contacts). The
  /// screen sees every contact found, as in forces().
  template <class Screen = no_contact_screen>
  void detect(particle_scene<D> s, const Screen& screen = Screen{}) {
    if (skin.needs_rebuild(s.particles.x, s.nodes.x)) rebuild(s);
    for (std::size_t e = 0; e < pairs_.size(); ++e) {
      bool held = false;
      if constexpr (bonding) held = Law::template intact<D>(pairs_.state[e]);
      pair_geometry<D> g;
      if (pair_contact(s.particles.x.data(), s.particles.r.data(), e, held, g)) {
        pairs_.active[e] = 1;
        if constexpr (Screen::active)
          screen.pair(pairs_.a[e], pairs_.b[e], g.overlap, pairs_.state[e]);
      } else if (pairs_.active[e]) {
        leave_contact(e);
      }
    }
    x_step_.assign(s.particles.x.begin(), s.particles.x.end());
    r_step_.assign(s.particles.r.begin(), s.particles.r.end());
    if constexpr (requires(index i) { bool(screen.own_side(i, i)); })
      detect_blocks(s, [&screen](index p, index f) { return screen.own_side(p, f); });
    else
      detect_blocks(s);
    if constexpr (Screen::active)
      for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
        const active_contact<D>& c = block_contacts_[i];
        screen.block(c.key.a, c.facet, c.overlap, block_history_.state(static_cast<index>(i)));
      }
    block_force_.assign(block_contacts_.size(), contact_force<D>{});
    detected_ = true;
    ++version_;
  }

  /// Sets every particle force to its weight (zero for fixed ones) and its torque to zero, then
  /// adds every contact's force and torque (pairs, then particle–block contacts) and the
  /// reactions on the block nodes.
  template <class Damp, class Screen = no_contact_screen>
  void forces(particle_scene<D> s, const vec<D>& gravity, double dt, const Damp& damp,
              const Screen& screen = Screen{}) {
    all_forces(s, gravity, dt, dt, damp, screen, block_pass::one_rate);
  }

  /// forces() with the particle–block contacts' increments taken over `block_dt`, the block
  /// nodes' last substep in a multi-rate step (the substeps before it advanced them with
  /// block_substep); a contact on prescribed nodes only takes no substeps and advances over dt.
  template <class Damp, class Screen = no_contact_screen>
  void forces_at_rates(particle_scene<D> s, const vec<D>& gravity, double dt, double block_dt,
                       const Damp& damp, const Screen& screen = Screen{}) {
    all_forces(s, gravity, dt, block_dt, damp, screen, block_pass::step_start);
  }

  /// A block-node substep h of a multi-rate step (solve/model.hpp): the particle–block contacts
  /// of the last detection advance by the increments of h (the particles move with their
  /// v^{n+½}, the nodes with their substep velocities), and their reactions are added to the
  /// block nodes only; the particles keep the forces of the step's start. Geometry (normal,
  /// contact point) is that of the detection, as between two detections at one rate.
  template <class Damp>
  void block_substep(particle_scene<D> s, double h, const Damp& damp) {
    evaluate_block_contacts(s, h, h, damp, no_contact_screen{}, block_pass::substep);
    apply_block_forces(s, false);
    ++version_;
  }

  /// The reactions on the block nodes of the last evaluation of the particle–block contacts, in
  /// key order, as they were added (empty unless record_block_reactions is set).
  const std::vector<block_reaction<D>>& block_reactions() const { return block_reactions_; }

  /// The particle–block spring rates on the nodes of the last add_springs, in key order (with
  /// defer_node_terms; empty otherwise).
  const std::vector<node_spring_rate>& node_spring_rates() const { return node_springs_; }

  /// How many particle–block contacts of the last detection touch a node that is not prescribed
  /// (the ones a multi-rate step advances at every block substep), ghosts' contacts not counted.
  std::size_t substepped_block_contacts(const node_store<D>& nodes) const {
    std::size_t count = 0;
    for (const active_contact<D>& c : block_contacts_) {
      if (!ghost.empty() && ghost[static_cast<std::size_t>(c.key.a)]) continue;  // the owner's
      bool prescribed = true;
      for (int j = 0; j < c.node_count && prescribed; ++j)
        prescribed = nodes.fully_fixed(c.nodes[j]);
      count += prescribed ? 0 : 1;
    }
    return count;
  }

  /// Adds `weight` × the force and torque that each particle–block contact of the last evaluation
  /// puts on its particle to that particle's entries of `impulse` and `angular_impulse` (the
  /// momentum bookkeeping of a multi-rate step, solve/model.hpp).
  void add_block_impulses(const particle_store<D>& ps, double weight, std::vector<vec<D>>& impulse,
                          std::vector<angular<D>>& angular_impulse) const {
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      if (block_prescribed_[i]) continue;  // no substeps: both sides at the particles' rate
      const active_contact<D>& c = block_contacts_[i];
      const contact_force<D>& f = block_force_[i];
      const auto p = static_cast<std::size_t>(c.key.a);
      impulse[p] += weight * f.force;
      angular_impulse[p] += weight * dimension<D>::torque(c.point - ps.x[c.key.a], f.force);
      if (c.facet != no_index) angular_impulse[p] += weight * f.torque;
    }
  }

  /// Adds to `bound` the springs of the current contacts and, for every free particle, those of
  /// one contact with a block and one with an equal particle that may form (docs/theory.md §2.3);
  /// adds to `nodes` (when given) Σ 2 w k / m of every free block node a particle touches. Each
  /// spring is booked in its class (core/time_step.hpp). Normal and tangential springs are summed:
  /// conservative by up to √(1 + (1 + m r²/I) k_t/k_n) for a single contact.
  void add_springs(particle_scene<D> s, bool lock_rotation, stable_step_bound& bound,
                   stable_step_bound* nodes = nullptr) {
    if (!detected_) detect(s);
    node_springs_.clear();
    const particle_store<D>& ps = s.particles;
    const double lever = lock_rotation ? 0.0 : 1.0 / dimension<D>::inertia_factor;
    const double inf = std::numeric_limits<double>::infinity();
    // The pair contacts first, then the particle–block ones: in key order a particle's pair and
    // block contacts interleave by the partner's index, a particle number or a cell number, so
    // the order of a particle's sum would depend on how the particles are numbered (a rank's
    // part of a decomposed scene numbers them apart from one rank, mpi/distributed_model.hpp).
    for (const bool block_pass : {false, true})
      for (const auto& c : contacts()) {
        if ((c.key.kind == contact_kind::particle_block) != block_pass) continue;
        const contact_stiffness k =
            Law::template stiffness<D>(params_of(s, c), kinematics(s, c, 0.0));
        if (c.key.kind == contact_kind::particle_block) {
          if (!ps.fixed[c.key.a]) {
            bound.add(step_class::particle_block_contacts, c.key.a, ps.m[c.key.a], inf, k.normal);
            bound.add(step_class::particle_block_contacts, c.key.a, ps.m[c.key.a], inf,
                      k.tangential, lever);
          }
          if (nodes)
            for (int j = 0; j < c.node_count; ++j) {
              const index n = c.nodes[j];
              if (!(s.nodes.m[n] > 0.0 && !s.nodes.fully_fixed(n))) continue;
              const double rate = 2.0 * c.weights[j] * (k.normal + k.tangential) / s.nodes.m[n];
              if (defer_node_terms)
                node_springs_.push_back({c.key, j, n, rate});
              else
                nodes->add_rate(step_class::particle_block_contacts, static_cast<std::size_t>(n),
                                rate);
            }
        } else {
          const index a = c.key.a, b = c.key.b;
          const double ma = ps.fixed[a] ? inf : ps.m[a];
          const double mb = ps.fixed[b] ? inf : ps.m[b];
          for (auto [i, mj] : {std::pair{a, mb}, std::pair{b, ma}}) {
            if (ps.fixed[i]) continue;
            bound.add(step_class::particle_contacts, i, ps.m[i], mj, k.normal);
            bound.add(step_class::particle_contacts, i, ps.m[i], mj, k.tangential, lever);
          }
        }
      }
    // Contacts that may form: with a block of a material paired with the particle's, and with
    // an equal particle of a paired material when there is another particle.
    const int materials = table_.materials();
    std::vector<char> block_material(static_cast<std::size_t>(materials), 0),
        particle_material(static_cast<std::size_t>(materials), 0);
    for (int m : s.cell_material)
      if (m < materials) block_material[m] = 1;
    for (int m : ps.material)
      if (m < materials) particle_material[m] = 1;
    for (index i = 0; i < ps.size(); ++i) {
      const int mi = ps.material[i];
      if (ps.fixed[i] || mi >= materials) continue;
      for (int other = 0; other < materials; ++other) {
        const params* found = table_.find(mi, other);
        if (!found) continue;
        contact_kinematics<D> k;
        k.reduced_mass = ps.m[i];
        if (block_material[other]) {
          k.kind = contact_kind::particle_block;
          k.radius_2 = ps.r[i];
          const contact_stiffness st = Law::template stiffness<D>(*found, k);
          bound.at_least(i, ps.m[i], st.normal + (1.0 + lever) * st.tangential);
        }
        if (particle_material[other] && ps.size() > 1) {
          k.kind = contact_kind::particle_particle;
          k.radius_1 = k.radius_2 = ps.r[i];
          const contact_stiffness st = Law::template stiffness<D>(*found, k);
          bound.at_least(i, ps.m[i], 2.0 * (st.normal + (1.0 + lever) * st.tangential));
        }
      }
    }
  }

  /// Puts the particle store in Morton order of cells one largest diameter wide and renumbers
  /// everything of the phase that holds particle indices: the pair list and its states
  /// (mirrored where the two bodies swap), the particle–block history and the waiting bonds.
  /// Returns the permutation: slot i now holds the particle that was at order[i].
  std::vector<index> sort_particles(particle_store<D>& particles) {
    using mirror = contact_state_mirror<Law>;
    if constexpr (!mirror::template available<D>) {
      (void)particles;
      fail("particle_phase: spatial sorting needs a contact law whose state can be mirrored ",
           "(contact_state_mirror, solve/spatial_sort.hpp)");
    } else {
      const auto n = static_cast<std::size_t>(particles.size());
      std::vector<index> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<index>(i);
      if (n < 2) return order;
      double r_max = 0.0;
      for (double r : particles.r) r_max = std::max(r_max, r);
      order = spatial_order<D>(particles.x, 2.0 * r_max);
      std::vector<index> now(n);  // old index → new index
      for (std::size_t i = 0; i < n; ++i) now[static_cast<std::size_t>(order[i])] = index(i);
      permute_particles<D>(particles, order);
      // Pairs: new numbers, a < b (mirroring swapped states), then sorted by (a, b).
      const std::size_t ne = pairs_.size();
      std::vector<std::size_t> by_key(ne);
      for (std::size_t e = 0; e < ne; ++e) {
        index a = now[static_cast<std::size_t>(pairs_.a[e])];
        index b = now[static_cast<std::size_t>(pairs_.b[e])];
        if (a > b) {
          std::swap(a, b);
          mirror::template apply<D>(pairs_.state[e]);
        }
        pairs_.a[e] = a;
        pairs_.b[e] = b;
        by_key[e] = e;
      }
      std::sort(by_key.begin(), by_key.end(), [this](std::size_t x, std::size_t y) {
        return std::pair{pairs_.a[x], pairs_.b[x]} < std::pair{pairs_.a[y], pairs_.b[y]};
      });
      pair_contact_list<D, state>& sorted = spare_;
      sorted.clear_topology();
      sorted.state.clear();
      sorted.active.clear();
      for (std::size_t e : by_key) {
        sorted.a.push_back(pairs_.a[e]);
        sorted.b.push_back(pairs_.b[e]);
        sorted.state.push_back(pairs_.state[e]);
        sorted.active.push_back(pairs_.active[e]);
      }
      std::swap(pairs_, spare_);
      // Particle–block contacts and waiting bonds: keyed histories with new numbers.
      const auto renumber = [&now](const contact_history<state>& h, bool pairs) {
        std::vector<std::pair<contact_key, state>> items;
        for (std::size_t i = 0; i < h.keys().size(); ++i) {
          contact_key k = h.keys()[i];
          state st = h.state(static_cast<index>(i));
          k.a = now[static_cast<std::size_t>(k.a)];
          if (pairs) {
            k.b = now[static_cast<std::size_t>(k.b)];
            if (k.a > k.b) {
              std::swap(k.a, k.b);
              mirror::template apply<D>(st);
            }
          }
          items.push_back({k, st});
        }
        std::sort(items.begin(), items.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        std::vector<contact_key> keys;
        std::vector<state> states;
        for (const auto& it : items) keys.push_back(it.first), states.push_back(it.second);
        return contact_history<state>::of(keys, states);
      };
      block_history_ = renumber(block_history_, false);
      waiting_ = renumber(waiting_, true);
      block_contacts_.clear();
      skin.invalidate();  // the recorded positions belong to the old numbering
      detected_ = false;
      ++version_;
      return order;
    }
  }

  /// Visits every contact of the last detection in key order as fn(contact, state&): pairs in
  /// contact (and intact bonds), then particle–block contacts, merged by key.
  template <class Fn>
  void visit_contacts(particle_scene<D> s, Fn&& fn) {
    struct entry {
      contact_key key;
      bool pair;
      std::size_t i;
    };
    std::vector<entry> all;
    for (std::size_t e = 0; e < pairs_.size(); ++e)
      if (pairs_.active[e])
        all.push_back({{pairs_.a[e], pairs_.b[e], contact_kind::particle_particle}, true, e});
    for (std::size_t i = 0; i < block_contacts_.size(); ++i)
      all.push_back({block_contacts_[i].key, false, i});
    std::sort(all.begin(), all.end(), [](const entry& x, const entry& y) { return x.key < y.key; });
    for (const entry& x : all) {
      if (x.pair) {
        pair_geometry<D> g;
        pair_contact(s.particles.x.data(), s.particles.r.data(), x.i, true, g);
        active_contact<D> c{x.key, g.normal, g.point, g.overlap};
        c.shift = image_.shift[pairs_.image[x.i]];
        fn(std::as_const(c), pairs_.state[x.i]);
      } else {
        fn(std::as_const(block_contacts_[x.i]), block_history_.state(static_cast<index>(x.i)));
      }
    }
    ++version_;
  }

  // ---- views ----

  /// Contacts of the last step, in key order, with their forces and states (intact bonds
  /// waiting for the next rebuild are in history() only). The per-step storage is per
  /// candidate; these views collect the contacts on demand and are kept until the next step.
  const std::vector<active_contact<D>>& contacts() const {
    refresh_view();
    return view_contacts_;
  }
  const std::vector<contact_force<D>>& contact_forces() const {
    refresh_view();
    return view_forces_;
  }
  const contact_history<state>& history() const {
    refresh_history();
    return view_history_;
  }
  /// Calls fn(key, state) for every particle–particle entry of history() in its order: a
  /// bond count every step reads only these (one pass over the candidates when no bond waits).
  template <class Fn>
  void visit_pair_history(Fn&& fn) const {
    const std::size_t np = std::min(pairs_.active.size(), pairs_.size());
    if (waiting_.size() == 0) {
      for (std::size_t e = 0; e < np; ++e)
        if (pairs_.active[e])
          fn(contact_key{pairs_.a[e], pairs_.b[e], contact_kind::particle_particle},
             pairs_.state[e]);
      return;
    }
    walk([&](source from, std::size_t i, const contact_key& key) {
      if (from != source::block) fn(key, state_of(from, i));
    });
  }
  /// Calls fn(key, state) for every entry of history() in its order, without collecting it
  /// (an observer that reads every state every step, such as a bond count).
  template <class Fn>
  void visit_history(Fn&& fn) const {
    walk([&](source from, std::size_t i, const contact_key& key) { fn(key, state_of(from, i)); });
  }
  /// Number of Verlet candidate pairs (touching or not) of the last rebuild.
  std::size_t candidate_count() const { return pairs_.size(); }
  /// Number of thread work chunks of the last rebuild.
  std::size_t pair_chunks() const { return pairs_.chunk_begin.size() - 1; }
  /// Number of broad-phase runs so far.
  long long rebuilds() const { return rebuilds_; }

  /// Parameters and kinematics of a collected contact (time-step estimates, Eq. 30).
  const params& params_of(particle_scene<D> s, const active_contact<D>& c) const {
    if (c.key.kind == contact_kind::particle_block)
      return contact_params(s.particles.material[c.key.a], s.cell_material[c.key.b]);
    return contact_params(s.particles.material[c.key.a], s.particles.material[c.key.b]);
  }

  /// Kinematics of contact c over a step dt; a particle–block contact's reduced mass takes the
  /// block's mass at the contact point (Σ w m of the nodes). A fully fixed node is an infinite
  /// mass (it takes any impulse without moving), so against a contact point that weighs one, or
  /// against a prescribed block, m* is the particle's mass.
  contact_kinematics<D> kinematics(particle_scene<D> s, const active_contact<D>& c,
                                   double dt) const {
    const particle_store<D>& ps = s.particles;
    contact_kinematics<D> k;
    k.kind = c.key.kind;
    k.normal = c.normal;
    k.overlap = c.overlap;
    k.dt = dt;
    if (c.key.kind == contact_kind::particle_block) {
      const index p = c.key.a;
      vec<D> v1 = vec<D>::Zero();
      double m1 = 0.0;
      bool immovable = false;
      for (int j = 0; j < c.node_count; ++j) {
        v1 += c.weights[j] * s.nodes.v[c.nodes[j]];
        m1 += c.weights[j] * s.nodes.m[c.nodes[j]];
        immovable = immovable || (c.weights[j] > 0.0 && s.nodes.fully_fixed(c.nodes[j]));
      }
      const vec<D> v2 = ps.v[p] + dimension<D>::spin_velocity(ps.w[p], c.point - ps.x[p]);
      k.du = (v2 - v1) * dt;
      k.radius_2 = ps.r[p];
      const double mp = ps.m[p];
      k.reduced_mass = m1 > 0.0 && !immovable ? mp * m1 / (mp + m1) : mp;
    } else {
      const index a = c.key.a, b = c.key.b;
      const vec<D> va = ps.v[a] + dimension<D>::spin_velocity(ps.w[a], c.point - ps.x[a]);
      const vec<D> vb =
          ps.v[b] + dimension<D>::spin_velocity(ps.w[b], c.point - (ps.x[b] + c.shift));
      k.du = (vb - va) * dt;
      k.radius_1 = ps.r[a];
      k.radius_2 = ps.r[b];
      k.reduced_mass = reduced_mass(ps, a, b);
    }
    return k;
  }

 private:
  static double reduced_mass(const particle_store<D>& ps, index a, index b) {
    const double ma = ps.m[a], mb = ps.m[b];
    if (ps.fixed[a] && !ps.fixed[b]) return mb;
    if (ps.fixed[b] && !ps.fixed[a]) return ma;
    return ma * mb / (ma + mb);
  }

  bool pair_contact(const vec<D>* x, const double* r, std::size_t e, bool held,
                    pair_geometry<D>& g) const {
    return pair_kernel_detail::pair_contact(pairs_, image_, x, r, e, held, contact_tolerance, g);
  }

  void leave_contact(std::size_t e) { pair_kernel_detail::leave_contact(pairs_, e); }

  /// Broad phase (with periodic images); pairs of two frozen particles are dropped.
  void find_candidates(particle_scene<D> s) {
    particle_store<D>& ps = s.particles;
    const double margin = skin.margin(contact_tolerance);
    if (box.any())
      for (auto& x : ps.x) box.wrap(x);
    facet_boxes<D>(s.nodes.x, s.facets, boxes_);
    const bool ghosts = !ghost.empty();
    const auto keep = [&ps, ghosts, this](index a, index b) {
      if (ghosts && ghost[static_cast<std::size_t>(a)] && ghost[static_cast<std::size_t>(b)])
        return false;
      return !(ps.fixed[a] == frozen_particle && ps.fixed[b] == frozen_particle);
    };
    if (box.any()) {
      double r_max = 0.0;
      for (double r : ps.r) r_max = std::max(r_max, r);
      images_.build(box, ps.x, ps.r, 2.0 * (r_max + margin));
      broad.find(span_of<vec<D>>(images_.centres()), span_of<double>(images_.radii()),
                 span_of<aabb<D>>(boxes_), margin, candidates_);
      images_.map(candidates_.particle_particle, pair_candidates_, keep);
      // Blocks are not periodic: only the real particles meet them.
      const index n = ps.size();
      std::erase_if(candidates_.particle_facet,
                    [n](const std::pair<index, index>& c) { return c.first >= n; });
    } else {
      broad.find(span_of<vec<D>>(ps.x), span_of<double>(ps.r), span_of<aabb<D>>(boxes_), margin,
                 candidates_);
      pair_candidates_.clear();
      for (const auto& [a, b] : candidates_.particle_particle)
        if (keep(a, b)) pair_candidates_.push_back({a, b, vec<D>::Zero()});
    }
    skin.rebuilt(ps.x, s.nodes.x);
  }

  /// Rebuilds the candidate pair list and moves the contact states onto it by key.
  void rebuild(particle_scene<D> s) {
    const particle_store<D>& ps = s.particles;
    find_candidates(s);
    image_.build(box);
    // The broad phase hands box overlaps; keep the pairs whose spheres are within the margin
    // (the Verlet criterion itself). In a dense packing this drops the diagonal neighbours,
    // about half of the boxes, which every step would otherwise test.
    {
      const double margin = skin.margin(contact_tolerance);
      std::erase_if(pair_candidates_, [&](const periodic_pair<D>& pc) {
        const double reach = ps.r[pc.a] + ps.r[pc.b] + margin;
        return (ps.x[pc.b] + pc.shift - ps.x[pc.a]).squaredNorm() > reach * reach;
      });
    }
    pair_contact_list<D, state>& next = spare_;
    next.clear_topology();
    // Intact bonds and waiting states stay candidates at any distance (a bond holds its pair
    // until it breaks).
    {
      std::size_t extra = 0;
      const auto add = [&](index a, index b) {
        const auto less = [](const periodic_pair<D>& p, std::pair<index, index> k) {
          return std::pair{p.a, p.b} < k;
        };
        const auto end =
            pair_candidates_.begin() + static_cast<std::ptrdiff_t>(pair_candidates_.size() - extra);
        const auto it = std::lower_bound(pair_candidates_.begin(), end, std::pair{a, b}, less);
        if (it != end && it->a == a && it->b == b) return;
        pair_candidates_.push_back({a, b, vec<D>::Zero()});
        ++extra;
      };
      if constexpr (bonding)
        for (std::size_t e = 0; e < pairs_.size(); ++e)
          if (Law::template intact<D>(pairs_.state[e])) add(pairs_.a[e], pairs_.b[e]);
      for (const contact_key& k : waiting_.keys()) add(k.a, k.b);
      if (extra > 0)
        std::sort(pair_candidates_.begin(), pair_candidates_.end(),
                  [](const periodic_pair<D>& p, const periodic_pair<D>& q) {
                    return std::pair{p.a, p.b} < std::pair{q.a, q.b};
                  });
    }
    const std::size_t ne = pair_candidates_.size();
    next.a.resize(ne);
    next.b.resize(ne);
    next.image.resize(ne);
    next.reduced_mass.resize(ne);
    next.state.resize(ne);
    next.active.resize(ne);
    std::size_t old = 0;
    for (std::size_t e = 0; e < ne; ++e) {
      const periodic_pair<D>& pc = pair_candidates_[e];
      const index a = pc.a, b = pc.b;
      next.a[e] = a;
      next.b[e] = b;
      next.image[e] = box.any() ? image_.code(box, pc.shift) : periodic_image_table<D>::none;
      next.reduced_mass[e] = reduced_mass(ps, a, b);
      // States of persisting pairs (both lists are sorted by (a, b)).
      while (old < pairs_.size() && std::pair{pairs_.a[old], pairs_.b[old]} < std::pair{a, b})
        ++old;
      const bool kept = old < pairs_.size() && pairs_.a[old] == a && pairs_.b[old] == b;
      next.state[e] = kept ? pairs_.state[old] : state{};
      next.active[e] = kept ? pairs_.active[old] : std::uint8_t{0};
    }
    for (std::size_t h = 0; h < waiting_.keys().size(); ++h) {
      const contact_key& k = waiting_.keys()[h];
      const auto it = std::lower_bound(next.a.begin(), next.a.end(),
                                       k.a);  // a ascending, then b within equal a
      auto e = static_cast<std::size_t>(it - next.a.begin());
      while (e < ne && next.a[e] == k.a && next.b[e] != k.b) ++e;
      require(e < ne && next.a[e] == k.a, "bond (", k.a, ", ", k.b, ") lost at a rebuild");
      next.state[e] = waiting_.state(static_cast<index>(h));
      next.active[e] = 1;
    }
    waiting_.clear();
    std::swap(pairs_, spare_);
    pairs_.index_by_chunk(static_cast<std::size_t>(ps.size()), particles_per_chunk, scene_ids);
    pairs_.reset_step_arrays();
    ++rebuilds_;
  }

  /// Particle–block contacts at the current positions, with their history. `own_side(p, f)`
  /// names the sides of replaced elements whose features particle p keeps past the narrow
  /// phase's rule 4c (detect/particle_block.hpp): a detection's screen may give it.
  template <class OwnSide = no_own_sides>
  void detect_blocks(particle_scene<D> s, const OwnSide& own_side = {}) {
    block_contacts_.clear();
    if (s.facets.empty()) {
      if (block_history_.size() > 0) block_history_.clear();
      return;
    }
    particle_block_contacts<D>(s.particles.x, s.particles.r, s.nodes.x, s.facets,
                               candidates_.particle_facet, contact_tolerance, block_hits_,
                               own_side);
    for (const auto& bc : block_hits_) {
      active_contact<D> c{{bc.particle, bc.cell, contact_kind::particle_block},
                          bc.hit.normal,
                          bc.hit.point,
                          -bc.hit.gap};
      c.nodes = bc.nodes;
      c.weights = bc.hit.weights;
      c.node_count = bc.hit.node_count;
      c.facet = bc.facet;
      block_contacts_.push_back(c);
    }
    const auto by_key = [](const active_contact<D>& x, const active_contact<D>& y) {
      return x.key < y.key;
    };
    int by_cell = -1;  // whether the facets are ordered by cell, found when first needed
    if constexpr (bonding) hold_open_bonds(s, by_cell);
    if (!std::is_sorted(block_contacts_.begin(), block_contacts_.end(), by_key))
      std::sort(block_contacts_.begin(), block_contacts_.end(), by_key);
    block_keys_.clear();
    for (const auto& c : block_contacts_) block_keys_.push_back(c.key);
    if (!std::equal(block_keys_.begin(), block_keys_.end(), block_history_.keys().begin(),
                    block_history_.keys().end())) {
      block_history_.merge(block_keys_, [&](std::size_t i, std::size_t, const contact_key& before) {
        return moved_on(s, before, block_contacts_[i], by_cell);
      });
    }
  }

  /// Whether a new particle–block contact `now` continues the vanished contact `before` of the
  /// same particle: the particle slid or rolled on to a facet that shares a node with a free
  /// facet of the cell it touched, and that cell still has free facets (a replacement did not
  /// delete it). Its shear force and rolling couple then carry on (the law turns them into the
  /// new contact plane) instead of starting from zero at every cell boundary, which let a
  /// particle on a finely meshed surface creep and slide too far.
  static bool moved_on(particle_scene<D> s, const contact_key& before, const active_contact<D>& now,
                       int& by_cell) {
    if (now.facet == no_index) return false;
    const auto& nodes = s.facets[static_cast<std::size_t>(now.facet)].nodes;
    const index cell = before.b;
    const auto shares = [&](const facet<D>& f) {
      if (f.cell != cell) return false;
      for (index n : f.nodes)
        if (std::find(nodes.begin(), nodes.end(), n) != nodes.end()) return true;
      return false;
    };
    if (!ordered_by_cell(s, by_cell)) return std::any_of(s.facets.begin(), s.facets.end(), shares);
    for (auto it = std::lower_bound(s.facets.begin(), s.facets.end(), cell,
                                    [](const facet<D>&f, index c) { return f.cell < c; });
         it != s.facets.end() && it->cell == cell; ++it)
      if (shares(*it)) return true;
    return false;
  }

  /// Whether the scene's facets are ordered by cell (free_facets() orders them so; a scene's own
  /// order is searched in full), found once per detection: `known` is −1 until then.
  static bool ordered_by_cell(particle_scene<D> s, int& known) {
    if (known < 0)
      known = std::is_sorted(s.facets.begin(), s.facets.end(),
                             [](const facet<D>& x, const facet<D>& y) { return x.cell < y.cell; })
                  ? 1
                  : 0;
    return known == 1;
  }

  /// The intact particle–block bonds of the history that the narrow phase did not find (their
  /// gap opened beyond the tolerance) stay contacts, on the closest feature of their cell's free
  /// facets found without the tolerance (the rules of detect/particle_block.hpp for one cell).
  /// Appended to block_contacts_ (sorted afterwards). A bond to a cell without free facets (it
  /// was replaced) is gone.
  void hold_open_bonds(particle_scene<D> s, int& by_cell) {
    const auto keys = block_history_.keys();
    if (keys.empty()) return;
    const auto by_key = [](const active_contact<D>& x, const contact_key& k) { return x.key < k; };
    const std::size_t found = block_contacts_.size();
    const bool sorted = std::is_sorted(block_contacts_.begin(), block_contacts_.end(),
                                       [](const auto& x, const auto& y) { return x.key < y.key; });
    const bool facets_by_cell = ordered_by_cell(s, by_cell);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const contact_key& k = keys[i];
      if (!Law::template intact<D>(block_history_.state(static_cast<index>(i)))) continue;
      const auto end = block_contacts_.begin() + static_cast<std::ptrdiff_t>(found);
      const auto it = sorted ? std::lower_bound(block_contacts_.begin(), end, k, by_key)
                             : std::find_if(block_contacts_.begin(), end,
                                            [&k](const auto& c) { return c.key == k; });
      if (it != end && it->key == k) continue;
      if (auto c = held_block_contact(s, k, facets_by_cell)) block_contacts_.push_back(*c);
    }
  }

  /// The contact of particle k.a with the closest free facet of cell k.b at any distance.
  std::optional<active_contact<D>> held_block_contact(particle_scene<D> s, const contact_key& k,
                                                      bool facets_by_cell) const {
    const index p = k.a;
    const auto facets = s.facets;
    const auto first =
        facets_by_cell
            ? std::lower_bound(facets.begin(), facets.end(), k.b,
                               [](const facet<D>& f, index cell) { return f.cell < cell; })
            : facets.begin();
    const double far = std::numeric_limits<double>::max();
    std::optional<active_contact<D>> best;
    double best_gap = far;
    for (auto f = first; f != facets.end(); ++f) {
      if (f->cell != k.b) {
        if (facets_by_cell) break;
        continue;
      }
      std::array<vec<D>, D> corners;
      for (int j = 0; j < D; ++j) corners[j] = s.nodes.x[f->nodes[j]];
      const vec<D> outward = facet_outward_normal<D>(corners);
      auto hit = particle_facet<D>(s.particles.x[p], s.particles.r[p], corners, far, outward);
      if (!hit || hit->gap >= best_gap) continue;
      if (hit->kind != feature_kind::point && hit->normal.dot(outward) < 0.0) continue;
      best_gap = hit->gap;
      active_contact<D> c{k, hit->normal, hit->point, -hit->gap};
      for (int j = 0; j < hit->node_count; ++j) c.nodes[j] = f->nodes[hit->local[j]];
      c.weights = hit->weights;
      c.node_count = hit->node_count;
      c.facet = static_cast<index>(f - facets.begin());
      best = c;
    }
    return best;
  }

  /// The pair kernel (solve/pair_kernel.hpp) with the phase's list, table and images.
  template <class Damp, class Screen>
  void pair_forces(particle_scene<D> s, const vec<D>& gravity, double dt, const Damp& damp,
                   const Screen& screen) {
    pair_kernel<Law>(pairs_, s.particles, table_, image_, gravity, dt, contact_tolerance, damp,
                     screen, kernel_scratch_);
    x_step_.assign(s.particles.x.begin(), s.particles.x.end());
    r_step_.assign(s.particles.r.begin(), s.particles.r.end());
  }

  /// Which evaluation of the particle–block contacts: a step at one rate, the start of a
  /// multi-rate step, or one of its block substeps (solve/model.hpp).
  enum class block_pass { one_rate, step_start, substep };

  template <class Damp, class Screen>
  void all_forces(particle_scene<D> s, const vec<D>& gravity, double dt, double block_dt,
                  const Damp& damp, const Screen& screen, block_pass pass) {
    if (skin.needs_rebuild(s.particles.x, s.nodes.x)) rebuild(s);
    detect_blocks(s);
    pair_forces(s, gravity, dt, damp, screen);
    evaluate_block_contacts(s, block_dt, dt, damp, screen, pass);
    apply_block_forces(s, true);
    detected_ = true;
    ++version_;
  }

  /// Particle–block contacts: kinematics and law for every contact over `dt` (threads); their
  /// forces and torques are added after the pairs by apply_block_forces, and the reactions on the
  /// block nodes (one pass in contact order, so every sum has a fixed order).
  template <class Damp, class Screen>
  void evaluate_block_contacts(particle_scene<D> s, double block_dt, double dt, const Damp& damp,
                               const Screen& screen, block_pass pass) {
    const auto nc = static_cast<std::ptrdiff_t>(block_contacts_.size());
    block_force_.resize(block_contacts_.size());
    const bool substep = pass == block_pass::substep;
    if (pass == block_pass::step_start) {
      block_prescribed_.resize(block_contacts_.size());
      for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
        const active_contact<D>& c = block_contacts_[i];
        bool all = true;
        for (int j = 0; j < c.node_count && all; ++j) all = s.nodes.fully_fixed(c.nodes[j]);
        block_prescribed_[i] = all ? 1 : 0;
      }
    }
    BPCM_PARALLEL_FOR(nc)
    for (std::ptrdiff_t i = 0; i < nc; ++i) {
      // A contact on prescribed nodes only has no substeps: its nodes' motion is given, so it
      // advances at the particles' rate and keeps its force over the substeps.
      const bool prescribed =
          pass != block_pass::one_rate && block_prescribed_[static_cast<std::size_t>(i)] != 0;
      if (substep && prescribed) continue;
      const double dt_i = prescribed ? dt : block_dt;
      const active_contact<D>& c = block_contacts_[static_cast<std::size_t>(i)];
      state& st = block_history_.state(static_cast<index>(i));
      if constexpr (Screen::active) screen.block(c.key.a, c.facet, c.overlap, st);
      const params& p = params_of(s, c);
      contact_kinematics<D> k = kinematics(s, c, dt_i);
      // Rolling resistance: the particle's spin against the rigid rotation of the facet.
      if constexpr (contact_law_traits<Law, D>::rolls)
        if (Law::rolls(p) && c.facet != no_index) {
          const auto& nodes = s.facets[static_cast<std::size_t>(c.facet)].nodes;
          k.rotation =
              (s.particles.w[c.key.a] - facet_rotation<D>(s.nodes, nodes).spin(s.nodes, nodes)) *
              dt_i;
        }
      if constexpr (contact_damping_policy<Damp>)
        k.normal_dashpot =
            damp.normal_dashpot(Law::template stiffness<D>(p, k).normal, k.reduced_mass, dt_i);
      block_force_[static_cast<std::size_t>(i)] = Law::template force<D>(p, st, k);
    }
  }

  /// Adds the forces of the evaluated particle–block contacts: to the particles (when
  /// `on_particles`) and their reactions on the block nodes, in contact order (recorded when
  /// record_block_reactions is set).
  void apply_block_forces(particle_scene<D> s, bool on_particles) {
    particle_store<D>& ps = s.particles;
    const bool record = record_block_reactions || defer_node_terms;
    if (record) block_reactions_.clear();
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const active_contact<D>& c = block_contacts_[i];
      const contact_force<D>& f = block_force_[i];
      block_reaction<D> r;
      r.key = c.key;
      r.nodes = c.nodes;
      r.weights = c.weights;
      r.node_count = c.node_count;
      r.force = f.force;
      // The law's couple on the particle, its reaction on the facet (no net force).
      r.has_couple = f.torque != dimension<D>::zero_angular() && c.facet != no_index;
      if (r.has_couple) {
        r.facet_nodes = s.facets[static_cast<std::size_t>(c.facet)].nodes;
        r.couple = -f.torque;
        r.rotation = facet_rotation<D>(s.nodes, r.facet_nodes);
      }
      if (on_particles) {
        ps.f[c.key.a] += f.force;
        ps.torque[c.key.a] += dimension<D>::torque(c.point - ps.x[c.key.a], f.force);
        if (r.has_couple) ps.torque[c.key.a] += f.torque;
      }
      if (!defer_node_terms) r.add_to(s.nodes);
      if (record) block_reactions_.push_back(r);
    }
  }

  /// Where an entry of the views comes from.
  enum class source { pair, block, waiting };

  /// Walks the contacts of the last step in key order as fn(source, i, key): the candidates in
  /// contact (sorted by (a, b)), the bonds waiting for the next rebuild that are not among them
  /// (sorted), and the particle–block contacts (sorted by key), merged without a sort.
  ///
  /// The particle–block entries are those of the keyed history, which after a detection are the
  /// detected contacts (what the views walk, `views`) and before the first one, after a restore,
  /// the restored states still to be matched: a history read then (a checkpoint written before
  /// the next step) keeps them.
  template <bool views = false, class Fn>
  void walk(Fn&& fn) const {
    const std::size_t np = std::min(pairs_.active.size(), pairs_.size());
    const auto block_key = [&](std::size_t i) {
      if constexpr (views)
        return block_contacts_[i].key;
      else
        return block_history_.keys()[i];
    };
    const std::size_t nb = views ? block_contacts_.size() : block_history_.keys().size();
    const auto waiting = waiting_.keys();
    std::size_t e = 0, w = 0, k = 0;
    const auto pair_key = [&](std::size_t i) {
      return contact_key{pairs_.a[i], pairs_.b[i], contact_kind::particle_particle};
    };
    while (e < np && !pairs_.active[e]) ++e;
    for (;;) {
      // The next particle–particle entry: a candidate in contact, or a waiting bond before it
      // (a waiting bond on a candidate in contact is that candidate's entry).
      while (w < waiting.size() && e < np && waiting[w].a == pairs_.a[e] &&
             waiting[w].b == pairs_.b[e])
        ++w;
      const bool has_pair = e < np;
      const bool has_wait = w < waiting.size();
      const bool take_wait = has_wait && (!has_pair || key_less(waiting[w], pair_key(e)));
      const bool has_pp = has_pair || has_wait;
      const contact_key pp = take_wait ? waiting[w] : (has_pair ? pair_key(e) : contact_key{});
      const bool has_block = k < nb;
      if (!has_pp && !has_block) return;
      if (has_block && (!has_pp || key_less(block_key(k), pp))) {
        fn(source::block, k, block_key(k));
        ++k;
      } else if (take_wait) {
        fn(source::waiting, w, pp);
        ++w;
      } else {
        fn(source::pair, e, pp);
        ++e;
        while (e < np && !pairs_.active[e]) ++e;
      }
    }
  }

  /// Collects the keys and states of the last step's contacts for history().
  void refresh_history() const {
    if (history_version_ == version_) return;
    history_version_ = version_;
    keys_.clear();
    walk([&](source, std::size_t, const contact_key& key) { keys_.push_back(key); });
    view_history_.clear();
    view_history_.merge(keys_);
    index j = 0;
    walk([&](source from, std::size_t i, const contact_key&) {
      view_history_.state(j++) = state_of(from, i);
    });
  }

  /// Collects the geometry and forces of the last step's contacts for contacts() and
  /// contact_forces() (waiting bonds have neither).
  void refresh_view() const {
    if (view_version_ == version_) return;
    view_version_ = version_;
    view_contacts_.clear();
    view_forces_.clear();
    walk<true>([&](source from, std::size_t i, const contact_key& key) {
      if (from == source::pair) {
        pair_geometry<D> g;
        pair_contact(x_step_.data(), r_step_.data(), i, true, g);
        active_contact<D> c{key, g.normal, g.point, g.overlap};
        c.shift = image_.shift[pairs_.image[i]];
        view_contacts_.push_back(c);
        view_forces_.push_back(pairs_.force[i]);
      } else if (from == source::block) {
        view_contacts_.push_back(block_contacts_[i]);
        view_forces_.push_back(i < block_force_.size() ? block_force_[i] : contact_force<D>{});
      }
    });
  }

  const state& state_of(source from, std::size_t i) const {
    if (from == source::pair) return pairs_.state[i];
    if (from == source::block) return block_history_.state(static_cast<index>(i));
    return waiting_.state(static_cast<index>(i));
  }

  bool detected_ = false;
  long version_ = 0;
  long long rebuilds_ = 0;
  contact_table<params> table_;
  std::vector<aabb<D>> boxes_;
  candidate_pairs<D> candidates_;
  std::vector<particle_block_contact<D>> block_hits_;
  periodic_images<D> images_;
  periodic_image_table<D> image_;
  std::vector<periodic_pair<D>> pair_candidates_;
  pair_contact_list<D, state> pairs_, spare_;
  std::vector<active_contact<D>> block_contacts_;
  std::vector<block_reaction<D>> block_reactions_;  // with record_block_reactions
  std::vector<node_spring_rate> node_springs_;      // with defer_node_terms
  std::vector<contact_force<D>> block_force_;
  std::vector<char> block_prescribed_;  // per particle–block contact: on prescribed nodes only
  std::vector<contact_key> block_keys_;
  contact_history<state> block_history_;
  contact_history<state> waiting_;  // bonds and restored pair states, until the next rebuild
  std::vector<vec<D>> x_step_;      // positions of the last contact evaluation (for the views)
  std::vector<double> r_step_;      // and their radii
  pair_kernel_scratch<D> kernel_scratch_;
  mutable long view_version_ = -1, history_version_ = -1;
  mutable std::vector<contact_key> keys_;
  mutable std::vector<active_contact<D>> view_contacts_;
  mutable std::vector<contact_force<D>> view_forces_;
  mutable contact_history<state> view_history_;
};

}  // namespace bpcm
