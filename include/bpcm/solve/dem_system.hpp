#pragma once
/// \file
/// A DEM system: particles against each other and against prescribed (fixed or moving) blocks.
/// It is a composition of the pieces a later `model<Config>` reuses — a broad phase and the
/// narrow phase (detect/), the contact history (solve/contact_history.hpp), a contact law
/// (law/), the force distribution on block nodes (couple/particle_block_force.hpp), a damping
/// policy and the leap-frog integrator (solve/particle_integrator.hpp) — all resolved at compile
/// time. One step:
///
///   1. when the Verlet skin says so: (optionally sort the store spatially,) broad phase, and the
///      candidate pair list (solve/pair_contact_list.hpp) rebuilt with the contact states moved
///      onto it by key; intact bonds stay candidates at any distance. Particle–block contacts
///      (one per particle and block cell) are found at x^n with their history;
///   2. forces: gravity, then per candidate pair the narrow phase at x^n and, in contact, the
///      kinematics at the contact point with the half-step velocities v^{n−½}, ω^{n−½}
///      (Eq. 15), the law and the force on both bodies; then the particle–block contacts;
///   3. integrate particles (damping per DOF), move the prescribed block nodes.
///
/// Between rebuilds a step touches no keyed structure: a candidate that leaves contact restarts
/// its state fresh, as a vanished contact does. contacts(), contact_forces() and history()
/// collect the contacts of the last step on demand.
///
/// Block nodes here are all prescribed (rigid boundaries moving at a given velocity); the
/// reaction forces the particles exert are accumulated in block_nodes.f for output.
///
/// Periodic boundaries (`box`, detect/periodic.hpp) act on particle pairs along any subset of
/// axes: a pair across a face carries the image offset of its second particle. Frozen particles
/// (freeze(), LAMMPS `fix freeze`) never move but keep their velocities, which enter the contact
/// dashpots; pairs of two frozen particles are not detected (LAMMPS `neigh_modify exclude`).
///
/// Threads: per-pair forces and torques are written into one slot per candidate, then every
/// particle gathers its pairs in ascending candidate order; one thread adds them to both
/// particles in the same (ascending) order as it goes. Forces, and the whole run, are therefore
/// bit-identical for any number of threads (solve/parallel.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/detect/brute_force.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/particle_block.hpp"
#include "bpcm/detect/particle_pair.hpp"
#include "bpcm/detect/periodic.hpp"
#include "bpcm/detect/verlet.hpp"
#include "bpcm/law/contact_batch.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/contact_history.hpp"
#include "bpcm/solve/damping.hpp"
#include "bpcm/solve/pair_contact_list.hpp"
#include "bpcm/solve/parallel.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/spatial_sort.hpp"
#include "bpcm/solve/time_step.hpp"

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
};

template <int D, class Law, damping_policy Damping = no_damping, class BroadPhase = brute_force>
requires contact_law<Law, D> && broad_phase<BroadPhase, D>
class dem_system {
 public:
  using params = typename Law::params;
  using state = typename Law::template state<D>;
  static constexpr double default_safety = 0.2;

  particle_store<D> particles;
  node_store<D> block_nodes;
  vec<D> gravity = vec<D>::Zero();
  Damping damping;
  BroadPhase broad;
  bool lock_rotation = false;
  /// Integrate the orientation (angle, quaternion) of the particles. Contacts of spheres do not
  /// depend on it; switch it off when nobody reads particles.q (saves the quaternion update).
  bool integrate_orientation = true;
  double contact_tolerance = 0.0;  ///< paper Eq. 2
  /// Broad-phase candidates are reused until something moved more than half this skin
  /// (detect/verlet.hpp); 0 rebuilds them whenever anything moved.
  verlet_skin<D> skin{0.0};
  /// Spatial sorting of the particle store (solve/spatial_sort.hpp) at every `sort_every`-th
  /// Verlet rebuild, the first one included; 0: never. Sorting renumbers the particles:
  /// particle_ids() says which particle (by its index when added) sits in each slot.
  long sort_every = 0;
  /// Work unit of the threads: the particles are cut into chunks of about this many candidate
  /// pairs (solve/pair_contact_list.hpp). The chunks do not depend on the thread count, so
  /// neither do the results; a different value reorders some force sums (round-off only).
  std::size_t pairs_per_chunk = 32768;
  /// Periodic axes for particles (none by default); set before the first step.
  periodic_box<D> box;
  double time = 0.0;

  explicit dem_system(Damping d = Damping{}, BroadPhase b = BroadPhase{}) : damping(d), broad(b) {}

  /// Adds a rigid block: the mesh's nodes, all prescribed at `velocity` (zero: fixed), its cells
  /// with material `material`. Returns the index of its first cell.
  index add_block(const simplex_mesh<D>& mesh, int material,
                  const vec<D>& velocity = vec<D>::Zero()) {
    require(material >= 0, "block material id must be >= 0, got ", material);
    require(!mesh.cells.empty(), "add_block: the mesh has no cells");
    const index offset = block_nodes.size();
    for (const vec<D>& x : mesh.nodes) block_nodes.prescribe(block_nodes.add(x), velocity);
    const index first = static_cast<index>(cells_.size());
    for (const auto& c : mesh.cells) {
      std::array<index, D + 1> g;
      for (int k = 0; k <= D; ++k) {
        require(c[k] >= 0 && c[k] < static_cast<index>(mesh.nodes.size()), "add_block: cell ",
                cells_.size() - first, " refers to node ", c[k], " of ", mesh.nodes.size());
        g[k] = c[k] + offset;
      }
      cells_.push_back(g);
      cell_material_.push_back(material);
    }
    facets_ = free_facets<D>(block_nodes.x, cells_);
    detected_ = false;
    skin.invalidate();
    return first;
  }

  /// Freezes particle i where it is (LAMMPS `fix freeze`): it never moves, its velocities are
  /// kept as given and enter the dashpots of its contacts; frozen pairs are not detected.
  void freeze(index i) {
    require(i >= 0 && i < particles.size(), "freeze: particle ", i, " does not exist (",
            particles.size(), " particles)");
    particles.fixed[i] = frozen_particle;
    skin.invalidate();
    detected_ = false;
  }

  /// Contact parameters between materials a and b (symmetric).
  void set_contact(int a, int b, const params& p) { table_.set(a, b, p); }

  const params& contact_params(int a, int b) const { return table_.at(a, b); }

  /// Bonds particles a and b with the initial strengths of their contact parameters; the bond
  /// holds them together (tension up to T·A_eq, Eq. 19) until it breaks, even across a gap.
  void bond(index a, index b) requires bonding_contact_law<Law, D> {
    require(a >= 0 && b >= 0 && a < particles.size() && b < particles.size() && a != b,
            "bond: bad particle pair (", a, ", ", b, ") for ", particles.size(), " particles");
    if (a > b) std::swap(a, b);
    const params& p = contact_params(particles.material[a], particles.material[b]);
    pending_bonds_.insert({a, b, contact_kind::particle_particle},
                          Law::template bonded_state<D>(p));
    skin.invalidate();  // the next rebuild makes the bond a candidate
    detected_ = false;
    ++version_;
  }

  /// Stable step 2/√(max λ) from the current contacts and, for every particle, one contact with
  /// a block and one with an equal particle that may form (solve/time_step.hpp). Normal and
  /// tangential springs are summed, which is conservative by up to √(1 + (1 + m r²/I) k_t/k_n)
  /// for a single contact.
  double critical_time_step() {
    if (!detected_) detect_geometry();
    const double lever = lock_rotation ? 0.0 : 1.0 / dimension<D>::inertia_factor;
    stable_step_bound bound(static_cast<std::size_t>(particles.size()));
    const double inf = std::numeric_limits<double>::infinity();
    for (const auto& c : contacts()) {
      const contact_kinematics<D> k = kinematics(c, 0.0);
      const contact_stiffness s = Law::template stiffness<D>(params_of(c), k);
      if (c.key.kind == contact_kind::particle_block) {
        if (!particles.fixed[c.key.a]) {
          bound.add(c.key.a, particles.m[c.key.a], inf, s.normal);
          bound.add(c.key.a, particles.m[c.key.a], inf, s.tangential, lever);
        }
      } else {
        const index a = c.key.a, b = c.key.b;
        const double ma = particles.fixed[a] ? inf : particles.m[a];
        const double mb = particles.fixed[b] ? inf : particles.m[b];
        for (auto [i, mj] : {std::pair{a, mb}, std::pair{b, ma}}) {
          if (particles.fixed[i]) continue;
          bound.add(i, particles.m[i], mj, s.normal);
          bound.add(i, particles.m[i], mj, s.tangential, lever);
        }
      }
    }
    // Contacts that may form: with a block of a material paired with the particle's, and with
    // an equal particle of a paired material when there is another particle.
    const int materials = table_.materials();
    std::vector<char> block_material(static_cast<std::size_t>(materials), 0),
        particle_material(static_cast<std::size_t>(materials), 0);
    for (int m : cell_material_)
      if (m < materials) block_material[m] = 1;
    for (int m : particles.material)
      if (m < materials) particle_material[m] = 1;
    for (index i = 0; i < particles.size(); ++i) {
      const int mi = particles.material[i];
      if (particles.fixed[i] || mi >= materials) continue;
      for (int other = 0; other < materials; ++other) {
        const params* found = table_.find(mi, other);
        if (!found) continue;
        const params& p = *found;
        contact_kinematics<D> k;
        k.reduced_mass = particles.m[i];
        if (block_material[other]) {
          k.kind = contact_kind::particle_block;
          k.radius_2 = particles.r[i];
          const contact_stiffness s = Law::template stiffness<D>(p, k);
          bound.at_least(i, particles.m[i], s.normal + (1.0 + lever) * s.tangential);
        }
        if (particle_material[other] && particles.size() > 1) {
          k.kind = contact_kind::particle_particle;
          k.radius_1 = k.radius_2 = particles.r[i];
          const contact_stiffness s = Law::template stiffness<D>(p, k);
          bound.at_least(i, particles.m[i], 2.0 * (s.normal + (1.0 + lever) * s.tangential));
        }
      }
    }
    return bound.critical();
  }

  /// Sets the time step; a step above critical_time_step() is rejected unless `force`.
  void set_time_step(double dt, bool force = false) {
    require(std::isfinite(dt) && dt > 0.0, "time step must be positive, got ", dt);
    if (!force) {
      const double crit = critical_time_step();
      require(dt <= crit, "time step ", dt, " s exceeds the stable estimate ", crit,
              " s of the particle contacts (docs/theory.md §2.3); use a smaller step or force it");
    }
    dt_ = dt;
  }

  /// Sets the time step to `safety` × critical_time_step().
  void use_stable_time_step(double safety = default_safety) {
    require(safety > 0.0 && safety <= 1.0, "time step safety factor must be in (0, 1], got ",
            safety);
    const double crit = critical_time_step();
    require(std::isfinite(crit),
            "no stable time step: no contact parameters for any particle (call set_contact)");
    dt_ = safety * crit;
  }

  double time_step() const { return dt_; }

  void step() { step_with(damping); }

  /// One step with another damping policy (e.g. local damping while settling).
  template <damping_policy Damp>
  void step_with(const Damp& damp) {
    if (dt_ <= 0.0) use_stable_time_step();
    if (skin.needs_rebuild(particles.x, block_nodes.x)) rebuild();
    detect_blocks();
    block_nodes.clear_forces();
    // 1.–2. Pairs: narrow phase, kinematics, law and torques per candidate, then the sums per
    // particle in ascending candidate order. One thread adds each pair's force to both particles
    // as it goes; several threads write per-pair slots that every particle gathers through its
    // CSR list. Both add the same terms in the same order, so the results are bit-identical.
    pair_forces(damp);
    block_forces(damp);
    leapfrog_particles<D>(particles, dt_, damp, {lock_rotation, integrate_orientation}, kick_);
    kick_ = 1.0;
    for (index n = 0; n < block_nodes.size(); ++n) block_nodes.x[n] += dt_ * block_nodes.v[n];
    time += dt_;
    detected_ = true;
    ++version_;
  }

  /// Steps until `t_end` (the last step ends within half a step of it).
  void run_until(double t_end) {
    if (dt_ <= 0.0) use_stable_time_step();
    while (time < t_end - 0.5 * dt_) step();
  }

  /// Sets every free particle at rest; the next step starts the leap-frog with a half kick.
  void restart_from_rest() {
    for (index i = 0; i < particles.size(); ++i) {
      if (particles.fixed[i]) continue;
      particles.v[i].setZero();
      particles.w[i] = dimension<D>::zero_angular();
    }
    kick_ = 0.5;
  }

  /// Lets the particles settle into their contacts before the clock starts: `duration` seconds
  /// of steps with local damping α (docs/theory.md §2.2), then restart_from_rest(). The contact
  /// forces built up (normal load, shear springs) are kept; `time` is not advanced. This is how a
  /// particle "placed at rest" on a slope is loaded without a start-up transient.
  void settle(double duration, double alpha = 0.8) {
    require(duration >= 0.0, "settle duration must be >= 0, got ", duration);
    if (dt_ <= 0.0) use_stable_time_step();
    const double t0 = time;
    const local_damping settle_damping(alpha);
    const auto steps = static_cast<long>(std::ceil(duration / dt_));
    for (long s = 0; s < steps; ++s) step_with(settle_damping);
    time = t0;
    restart_from_rest();
  }

  /// Contacts of the last step, in key order, with their forces and states. The per-step
  /// storage is per candidate (solve/pair_contact_list.hpp); these views collect the contacts
  /// on demand and are kept until the next step.
  const std::vector<active_contact<D>>& contacts() const {
    refresh_view();
    return view_contacts_;
  }
  const std::vector<contact_force<D>>& contact_forces() const {
    refresh_view();
    return view_forces_;
  }
  const contact_history<state>& history() const {
    refresh_view();
    return view_history_;
  }
  const std::vector<facet<D>>& facets() const { return facets_; }
  /// Number of Verlet candidate pairs (touching or not) of the last rebuild.
  std::size_t candidate_count() const { return pairs_.size(); }
  /// Number of thread work chunks of the last rebuild.
  std::size_t pair_chunks() const { return pairs_.chunk_begin.size() - 1; }
  /// Number of broad-phase rebuilds so far.
  long rebuilds() const { return rebuilds_; }
  /// Number of spatial sorts so far.
  long sorts() const { return sorts_; }

  /// ids[i]: the index particle i had when it was added (the store order before any sort).
  std::vector<index> particle_ids() const {
    std::vector<index> ids = ids_;
    for (auto i = static_cast<index>(ids.size()); i < particles.size(); ++i) ids.push_back(i);
    return ids;
  }

 private:
  static constexpr bool bonding = bonding_contact_law<Law, D>;

  const params& params_of(const active_contact<D>& c) const {
    if (c.key.kind == contact_kind::particle_block)
      return contact_params(particles.material[c.key.a], cell_material_[c.key.b]);
    return contact_params(particles.material[c.key.a], particles.material[c.key.b]);
  }

  double reduced_mass(index a, index b) const {
    const double ma = particles.m[a], mb = particles.m[b];
    if (particles.fixed[a] && !particles.fixed[b]) return mb;
    if (particles.fixed[b] && !particles.fixed[a]) return ma;
    return ma * mb / (ma + mb);
  }

  /// Kinematics of a collected contact (critical_time_step; the step kernels inline their own).
  contact_kinematics<D> kinematics(const active_contact<D>& c, double dt) const {
    contact_kinematics<D> k;
    k.kind = c.key.kind;
    k.normal = c.normal;
    k.overlap = c.overlap;
    k.dt = dt;
    if (c.key.kind == contact_kind::particle_block) {
      const index p = c.key.a;
      vec<D> v1 = vec<D>::Zero();
      for (int j = 0; j < c.node_count; ++j) v1 += c.weights[j] * block_nodes.v[c.nodes[j]];
      const vec<D> v2 =
          particles.v[p] + dimension<D>::spin_velocity(particles.w[p], c.point - particles.x[p]);
      k.du = (v2 - v1) * dt;
      k.radius_2 = particles.r[p];
      k.reduced_mass = particles.m[p];
    } else {
      const index a = c.key.a, b = c.key.b;
      const vec<D> va =
          particles.v[a] + dimension<D>::spin_velocity(particles.w[a], c.point - particles.x[a]);
      const vec<D> vb = particles.v[b] + dimension<D>::spin_velocity(
                                             particles.w[b], c.point - (particles.x[b] + c.shift));
      k.du = (vb - va) * dt;
      k.radius_1 = particles.r[a];
      k.radius_2 = particles.r[b];
      k.reduced_mass = reduced_mass(a, b);
    }
    return k;
  }

  /// The geometry of a particle pair in contact (particle_particle of
  /// geometry/narrow_phase.hpp, with the same arithmetic).
  struct pair_geometry {
    vec<D> normal;  ///< a → b
    vec<D> point;
    double overlap;
  };

  /// Narrow phase of candidate e at positions `x`: false when the two are farther apart than
  /// the contact reach, unless `held` (an intact bond holds them at any distance).
  bool pair_contact(std::size_t e, const vec<D>* x, bool held, pair_geometry& g) const {
    const index a = pairs_.a[e], b = pairs_.b[e];
    const vec<D> xa = x[a];
    const vec<D> d = (x[b] + image_.shift[pairs_.image[e]]) - xa;
    const double dist2 = d.squaredNorm();
    const double ra = particles.r[a], rb = particles.r[b];
    const double reach = ra + rb + contact_tolerance;
    if (!held && dist2 > reach * reach) return false;
    const double dist = std::sqrt(dist2);
    if (!held && !(dist <= reach)) return false;
    if (!(dist > 0.0)) coincident(a, b);
    g.normal = d * (1.0 / dist);  // one division instead of D
    const double gap = dist - ra - rb;
    g.point = xa + (ra + 0.5 * gap) * g.normal;
    g.overlap = -gap;
    return true;
  }

  [[noreturn, gnu::noinline, gnu::cold]] void coincident(index a, index b) const {
    fail("particles ", a, " and ", b, " have coincident centres at (", particles.x[a].transpose(),
         ")");
  }

  /// A candidate that left contact: its state restarts fresh (a vanished contact's state is
  /// dropped), its force and torque slots read zero.
  void leave_contact(std::size_t e) {
    pairs_.active[e] = 0;
    pairs_.state[e] = state{};
    pairs_.force[e] = contact_force<D>{};
    pairs_.torque_b[e] = dimension<D>::zero_angular();
  }

  /// Candidates are processed in blocks: a branch-free pass marks the ones in contact and
  /// lists them, then the force pass runs over that list only (no unpredictable in/out branch
  /// per candidate), while the block's data are still in cache.
  static constexpr std::size_t pair_block = 128;
  /// Laws with a batched form (law/contact_batch.hpp) run the force pass in SIMD lanes; bonds
  /// (which hold pairs beyond contact) take the scalar path.
  static constexpr bool batched = batch_contact_law<Law, D> && !bonding;

  /// Adds the force and torques of pair e to a and, for a pair within one chunk, to b; a cross
  /// pair leaves b's torque in its slot (its force is in the record), gathered after the chunks.
  void deliver(std::size_t e, const vec<D>& force, const angular<D>& ta, const angular<D>& tb) {
    const index a = pairs_.a[e], b = pairs_.b[e];
    if (pairs_.cross[e]) {
      pairs_.torque_b[e] = tb;
    } else {
      particles.f[b] += force;
      particles.torque[b] += tb;
    }
    particles.f[a] += -force;
    particles.torque[a] += ta;
  }

  /// The force kernel over all candidates, chunk by chunk (solve/pair_contact_list.hpp): every
  /// thread adds the forces of its chunks' pairs to the particles of those chunks as it finds
  /// them, then every particle gathers the pairs that reached it across a chunk boundary. The
  /// order of every particle's sum is fixed by the candidate order, whatever the thread count.
  /// Flattened: the law and the vector algebra inline into one loop body.
  template <class Damp>
  [[gnu::flatten]] void pair_forces(const Damp& damp) {
    const index np = particles.size();
    [[maybe_unused]] const std::size_t ne = pairs_.size();  // without OpenMP: unused
    const double dt = dt_;
    const double tol = contact_tolerance;
    const vec<D>* x = particles.x.data();
    const double* r = particles.r.data();
    const index* pa = pairs_.a.data();
    const index* pb = pairs_.b.data();
    const std::uint8_t* image = pairs_.image.data();
    std::uint8_t* active = pairs_.active.data();
    // One material with its parameters set: no table look-up per contact.
    const params* only = table_.only_material();
    if (only && !std::all_of(particles.material.begin(), particles.material.end(),
                             [](int m) { return m == 0; }))
      only = nullptr;
    BPCM_PARALLEL_FOR(np)
    for (index q = 0; q < np; ++q) {
      particles.f[q] = particles.fixed[q] ? vec<D>::Zero() : (particles.m[q] * gravity).eval();
      particles.torque[q] = dimension<D>::zero_angular();
    }
    // The batched pass reads centre and radius of both particles of every candidate: one
    // packed record per particle (one cache line instead of two), copied once per step.
    if constexpr (batched) {
      centre_radius_.resize(static_cast<std::size_t>(np));
      BPCM_PARALLEL_FOR(np)
      for (index q = 0; q < np; ++q) {
        centre_radius_[static_cast<std::size_t>(q)].template head<D>() = x[q];
        centre_radius_[static_cast<std::size_t>(q)][D] = r[q];
      }
    }
    const packed_ball* cr = centre_radius_.data();
    const auto chunks = static_cast<std::ptrdiff_t>(pairs_.chunk_begin.size()) - 1;
    BPCM_PARALLEL_FOR_DYNAMIC(static_cast<std::ptrdiff_t>(ne))
    for (std::ptrdiff_t c = 0; c < chunks; ++c)
      for (std::size_t lo = pairs_.chunk_begin[static_cast<std::size_t>(c)],
                       end = pairs_.chunk_begin[static_cast<std::size_t>(c) + 1];
           lo < end; lo += pair_block) {
        const std::size_t hi = std::min(end, lo + pair_block);
        std::array<std::uint32_t, pair_block> hit;
        std::size_t hits = 0;
        if constexpr (batched) {
          pair_batch<D, pair_block> batch;
          typename Law::template lanes<D, pair_block> law;
          // In contact or not, for the whole block first: no store depends on an earlier
          // candidate's outcome, so the loads of successive candidates overlap. Then the hits
          // are listed (a chain of cheap additions only).
          std::array<std::uint8_t, pair_block> touch;
          for (std::size_t e = lo; e < hi; ++e) {
            const index a = pa[e], b = pb[e];
            const vec<D> d =
                (cr[b].template head<D>() + image_.shift[image[e]]) - cr[a].template head<D>();
            const double reach = cr[a][D] + cr[b][D] + tol;
            touch[e - lo] = d.squaredNorm() <= reach * reach;
          }
          for (std::size_t e = lo; e < hi; ++e) {
            const std::uint8_t t = touch[e - lo];
            hit[hits] = static_cast<std::uint32_t>(e);
            hits += t;
            if (active[e] && !t) leave_contact(e);  // rare: a contact opened
            active[e] = t;
          }
          batch.size = hits;
          batch.dt = dt;
          for (std::size_t j = 0; j < hits; ++j) {
            const std::size_t e = hit[j];
            const index a = pa[e], b = pb[e];
            const params& p =
                only ? *only : contact_params(particles.material[a], particles.material[b]);
            const vec<D> d =
                (cr[b].template head<D>() + image_.shift[image[e]]) - cr[a].template head<D>();
            if (!(d.squaredNorm() > 0.0)) coincident(a, b);
            for (int c = 0; c < D; ++c) {
              batch.d[c][j] = d[c];
              batch.dv[c][j] = particles.v[b][c] - particles.v[a][c];
            }
            if constexpr (D == 2) {
              batch.wa[0][j] = particles.w[a];
              batch.wb[0][j] = particles.w[b];
            } else {
              for (int c = 0; c < 3; ++c) {
                batch.wa[c][j] = particles.w[a][c];
                batch.wb[c][j] = particles.w[b][c];
              }
            }
            batch.ra[j] = cr[a][D];
            batch.rb[j] = cr[b][D];
            batch.mass[j] = pairs_.reduced_mass[e];
            batch.cn[j] = 0.0;
            if constexpr (contact_damping_policy<Damp>) {
              contact_kinematics<D> kin;
              kin.radius_1 = r[a];
              kin.radius_2 = r[b];
              kin.reduced_mass = batch.mass[j];
              batch.cn[j] =
                  damp.normal_dashpot(Law::template stiffness<D>(p, kin).normal, batch.mass[j], dt);
            }
            Law::template load<D>(law, j, p, pairs_.state[e]);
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
                particles.f[run] = fa;
                particles.torque[run] = ta_sum;
              }
              run = a;
              fa = particles.f[a];
              ta_sum = particles.torque[a];
            }
            // The force is taken from the lanes, not read back from the record just written
            // (a load from the upper half of a wide store stalls its forwarding).
            vec<D> force;
            for (int c = 0; c < D; ++c) force[c] = batch.force[c][j];
            contact_force<D>& f = pairs_.force[e];
            Law::template store<D>(law, j, pairs_.state[e], f);
            f.force = force;
            f.normal = batch.normal_force[j];
            angular<D> ta, tb;
            if constexpr (D == 2) {
              ta = batch.torque_a[0][j];
              tb = batch.torque_b[0][j];
            } else {
              for (int c = 0; c < 3; ++c) {
                ta[c] = batch.torque_a[c][j];
                tb[c] = batch.torque_b[c][j];
              }
            }
            if (pairs_.cross[e]) {
              pairs_.torque_b[e] = tb;
            } else {
              particles.f[b] += force;
              particles.torque[b] += tb;
            }
            fa += -force;
            ta_sum += ta;
          }
          if (run != no_index) {
            particles.f[run] = fa;
            particles.torque[run] = ta_sum;
          }
        } else {
          for (std::size_t e = lo; e < hi; ++e) {
            const index a = pa[e], b = pb[e];
            const vec<D> d = (x[b] + image_.shift[image[e]]) - x[a];
            const double reach = r[a] + r[b] + tol;
            bool touch = d.squaredNorm() <= reach * reach;
            if constexpr (bonding) touch = touch || Law::template intact<D>(pairs_.state[e]);
            hit[hits] = static_cast<std::uint32_t>(e);
            hits += touch;
            if (active[e] && !touch) leave_contact(e);  // rare: a contact opened
            active[e] = touch;
          }
          for (std::size_t j = 0; j < hits; ++j) {
            const std::size_t e = hit[j];
            bool held = false;
            if constexpr (bonding) held = Law::template intact<D>(pairs_.state[e]);
            pair_geometry g;
            if (!pair_contact(e, x, held, g)) {  // only at the rounding edge of the first test
              leave_contact(e);
              continue;
            }
            const index a = pa[e], b = pb[e];
            const params& p =
                only ? *only : contact_params(particles.material[a], particles.material[b]);
            const vec<D> ra = g.point - x[a];
            const vec<D> rb = g.point - (x[b] + image_.shift[image[e]]);
            contact_kinematics<D> kin;
            kin.kind = contact_kind::particle_particle;
            kin.normal = g.normal;
            kin.overlap = g.overlap;
            kin.dt = dt;
            const vec<D> va = particles.v[a] + dimension<D>::spin_velocity(particles.w[a], ra);
            const vec<D> vb = particles.v[b] + dimension<D>::spin_velocity(particles.w[b], rb);
            kin.du = (vb - va) * dt;
            kin.radius_1 = r[a];
            kin.radius_2 = r[b];
            kin.reduced_mass = pairs_.reduced_mass[e];
            if constexpr (contact_damping_policy<Damp>)
              kin.normal_dashpot = damp.normal_dashpot(Law::template stiffness<D>(p, kin).normal,
                                                       kin.reduced_mass, dt);
            const contact_force<D> f = Law::template force<D>(p, pairs_.state[e], kin);
            pairs_.force[e] = f;
            deliver(e, f.force, dimension<D>::torque(ra, (-f.force).eval()),
                    dimension<D>::torque(rb, f.force));
          }
        }
      }
    BPCM_PARALLEL_FOR(np)
    for (index q = 0; q < np; ++q) {
      const auto end = pairs_.offset[static_cast<std::size_t>(q) + 1];
      for (index s = pairs_.offset[static_cast<std::size_t>(q)]; s < end; ++s) {
        const auto e = static_cast<std::size_t>(pairs_.entries[static_cast<std::size_t>(s)]);
        particles.f[q] += pairs_.force[e].force;
        particles.torque[q] += pairs_.torque_b[e];
      }
    }
    x_step_.assign(particles.x.begin(), particles.x.end());
  }

  /// Particle–block contacts: kinematics, law, torques, added after the pairs (serial, in
  /// contact order), and the reactions on the block nodes.
  template <class Damp>
  void block_forces(const Damp& damp) {
    block_force_.resize(block_contacts_.size());
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const active_contact<D>& c = block_contacts_[i];
      const params& p = params_of(c);
      contact_kinematics<D> k = kinematics(c, dt_);
      if constexpr (contact_damping_policy<Damp>)
        k.normal_dashpot =
            damp.normal_dashpot(Law::template stiffness<D>(p, k).normal, k.reduced_mass, dt_);
      const contact_force<D> f =
          Law::template force<D>(p, block_history_.state(static_cast<index>(i)), k);
      block_force_[i] = f;
      const index q = c.key.a;
      particles.f[q] += f.force;
      particles.torque[q] += dimension<D>::torque(c.point - particles.x[q], f.force);
      for (int j = 0; j < c.node_count; ++j) block_nodes.f[c.nodes[j]] -= c.weights[j] * f.force;
    }
  }

  /// Broad phase (with periodic images) when the Verlet skin says so; pairs of frozen
  /// particles are dropped there.
  void find_candidates() {
    const double margin = skin.margin(contact_tolerance);
    if (box.any())
      for (auto& x : particles.x) box.wrap(x);
    facet_boxes<D>(block_nodes.x, facets_, boxes_);
    const auto keep = [this](index a, index b) {
      return !(particles.fixed[a] == frozen_particle && particles.fixed[b] == frozen_particle);
    };
    if (box.any()) {
      double r_max = 0.0;
      for (double r : particles.r) r_max = std::max(r_max, r);
      images_.build(box, particles.x, particles.r, 2.0 * (r_max + margin));
      broad.find(span_of<vec<D>>(images_.centres()), span_of<double>(images_.radii()),
                 span_of<aabb<D>>(boxes_), margin, candidates_);
      images_.map(candidates_.particle_particle, pair_candidates_, keep);
      // Blocks are not periodic: only the real particles meet them.
      const index n = particles.size();
      std::erase_if(candidates_.particle_facet,
                    [n](const std::pair<index, index>& c) { return c.first >= n; });
    } else {
      broad.find(span_of<vec<D>>(particles.x), span_of<double>(particles.r),
                 span_of<aabb<D>>(boxes_), margin, candidates_);
      pair_candidates_.clear();
      for (const auto& [a, b] : candidates_.particle_particle)
        if (keep(a, b)) pair_candidates_.push_back({a, b, vec<D>::Zero()});
    }
    skin.rebuilt(particles.x, block_nodes.x);
  }

  /// Rebuilds the candidate pair list and moves the contact states onto it by key.
  void rebuild() {
    if (sort_every > 0 && rebuilds_ % sort_every == 0) sort_particles();
    find_candidates();
    image_.build(box);
    // The broad phase hands box overlaps; keep the pairs whose spheres are within the margin
    // (the Verlet criterion itself). In a dense packing this drops the diagonal neighbours,
    // about half of the boxes, which every step would otherwise test.
    {
      const double margin = skin.margin(contact_tolerance);
      std::erase_if(pair_candidates_, [&](const periodic_pair<D>& pc) {
        const double reach = particles.r[pc.a] + particles.r[pc.b] + margin;
        return (particles.x[pc.b] + pc.shift - particles.x[pc.a]).squaredNorm() > reach * reach;
      });
    }
    pair_contact_list<D, state>& next = spare_;
    next.clear_topology();
    // Intact bonds stay candidates at any distance (the bond holds them until it breaks).
    if constexpr (bonding) {
      std::size_t extra = 0;
      const auto add_bond = [&](index a, index b) {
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
      for (std::size_t e = 0; e < pairs_.size(); ++e)
        if (Law::template intact<D>(pairs_.state[e])) add_bond(pairs_.a[e], pairs_.b[e]);
      for (const contact_key& k : pending_bonds_.keys()) add_bond(k.a, k.b);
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
      next.reduced_mass[e] = reduced_mass(a, b);
      // States of persisting pairs (both lists are sorted by (a, b)).
      while (old < pairs_.size() && std::pair{pairs_.a[old], pairs_.b[old]} < std::pair{a, b})
        ++old;
      const bool kept = old < pairs_.size() && pairs_.a[old] == a && pairs_.b[old] == b;
      next.state[e] = kept ? pairs_.state[old] : state{};
      next.active[e] = kept ? pairs_.active[old] : std::uint8_t{0};
    }
    for (std::size_t h = 0; h < pending_bonds_.keys().size(); ++h) {
      const contact_key& k = pending_bonds_.keys()[h];
      const auto it = std::lower_bound(next.a.begin(), next.a.end(),
                                       k.a);  // a ascending, then b within equal a
      auto e = static_cast<std::size_t>(it - next.a.begin());
      while (e < ne && next.a[e] == k.a && next.b[e] != k.b) ++e;
      require(e < ne && next.a[e] == k.a, "bond (", k.a, ", ", k.b, ") lost at a rebuild");
      next.state[e] = pending_bonds_.state(static_cast<index>(h));
      next.active[e] = 1;
    }
    pending_bonds_.clear();
    std::swap(pairs_, spare_);
    pairs_.index_by_chunk(static_cast<std::size_t>(particles.size()), pairs_per_chunk);
    pairs_.reset_step_arrays();
    ++rebuilds_;
  }

  /// Puts the store in Morton order of cells one largest diameter wide and renumbers
  /// everything that holds particle indices: the pair list and its states (mirrored where the
  /// two bodies swap), the block-contact history, waiting bonds and the ids.
  void sort_particles() {
    using mirror = contact_state_mirror<Law>;
    if constexpr (!mirror::template available<D>) {
      fail("dem_system: sort_every needs a contact law whose state can be mirrored ",
           "(contact_state_mirror, solve/spatial_sort.hpp)");
    } else {
      const auto n = static_cast<std::size_t>(particles.size());
      if (n < 2) return;
      double r_max = 0.0;
      for (double r : particles.r) r_max = std::max(r_max, r);
      const std::vector<index> order = spatial_order<D>(particles.x, 2.0 * r_max);
      std::vector<index> now(n);  // old index → new index
      for (std::size_t i = 0; i < n; ++i) now[static_cast<std::size_t>(order[i])] = index(i);
      permute_particles<D>(particles, order);
      std::vector<index> ids = particle_ids();
      ids_.resize(n);
      for (std::size_t i = 0; i < n; ++i) ids_[i] = ids[static_cast<std::size_t>(order[i])];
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
      // Block contacts and waiting bonds: keyed histories with new numbers.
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
        contact_history<state> out;
        std::vector<contact_key> keys;
        for (const auto& it : items) keys.push_back(it.first);
        out.merge(keys);
        for (std::size_t i = 0; i < items.size(); ++i)
          out.state(static_cast<index>(i)) = items[i].second;
        return out;
      };
      block_history_ = renumber(block_history_, false);
      pending_bonds_ = renumber(pending_bonds_, true);
      block_contacts_.clear();
      ++sorts_;
      ++version_;
    }
  }

  /// Particle–block contacts at the current positions, with their history.
  void detect_blocks() {
    block_contacts_.clear();
    if (facets_.empty()) {
      if (block_history_.size() > 0) block_history_.clear();
      return;
    }
    particle_block_contacts<D>(particles.x, particles.r, block_nodes.x, facets_,
                               candidates_.particle_facet, contact_tolerance, block_hits_);
    for (const auto& bc : block_hits_) {
      active_contact<D> c{{bc.particle, bc.cell, contact_kind::particle_block},
                          bc.hit.normal,
                          bc.hit.point,
                          -bc.hit.gap};
      c.nodes = bc.nodes;
      c.weights = bc.hit.weights;
      c.node_count = bc.hit.node_count;
      block_contacts_.push_back(c);
    }
    const auto by_key = [](const active_contact<D>& x, const active_contact<D>& y) {
      return x.key < y.key;
    };
    if (!std::is_sorted(block_contacts_.begin(), block_contacts_.end(), by_key))
      std::sort(block_contacts_.begin(), block_contacts_.end(), by_key);
    block_keys_.clear();
    for (const auto& c : block_contacts_) block_keys_.push_back(c.key);
    block_history_.merge(block_keys_);
  }

  /// Contacts at the current positions without forces (critical_time_step before a step).
  void detect_geometry() {
    if (skin.needs_rebuild(particles.x, block_nodes.x)) rebuild();
    for (std::size_t e = 0; e < pairs_.size(); ++e) {
      bool held = false;
      if constexpr (bonding) held = Law::template intact<D>(pairs_.state[e]);
      pair_geometry g;
      if (pair_contact(e, particles.x.data(), held, g)) {
        pairs_.active[e] = 1;
      } else if (pairs_.active[e]) {
        leave_contact(e);
      }
    }
    x_step_.assign(particles.x.begin(), particles.x.end());
    detect_blocks();
    block_force_.assign(block_contacts_.size(), contact_force<D>{});
    detected_ = true;
    ++version_;
  }

  /// Collects the contacts of the last step (pairs, bonds waiting for the next rebuild, blocks)
  /// in key order for contacts(), contact_forces() and history().
  void refresh_view() const {
    if (view_version_ == version_) return;
    view_version_ = version_;
    struct entry {
      contact_key key;
      int source;  // 0: pair candidate, 1: block contact, 2: pending bond
      std::size_t i;
    };
    std::vector<entry> all;
    for (std::size_t e = 0; e < pairs_.active.size() && e < pairs_.size(); ++e)
      if (pairs_.active[e])
        all.push_back({{pairs_.a[e], pairs_.b[e], contact_kind::particle_particle}, 0, e});
    for (std::size_t i = 0; i < block_contacts_.size(); ++i)
      all.push_back({block_contacts_[i].key, 1, i});
    const auto pair_end =
        all.begin() + static_cast<std::ptrdiff_t>(std::count_if(
                          all.begin(), all.end(), [](const entry& x) { return x.source == 0; }));
    std::vector<entry> waiting;
    for (std::size_t h = 0; h < pending_bonds_.keys().size(); ++h) {
      const contact_key& k = pending_bonds_.keys()[h];
      const auto it = std::lower_bound(
          all.begin(), pair_end, k, [](const entry& x, const contact_key& y) { return x.key < y; });
      if (it == pair_end || it->key != k) waiting.push_back({k, 2, h});
    }
    all.insert(all.end(), waiting.begin(), waiting.end());
    std::sort(all.begin(), all.end(), [](const entry& x, const entry& y) { return x.key < y.key; });
    view_contacts_.clear();
    view_forces_.clear();
    std::vector<contact_key> keys;
    for (const entry& x : all) keys.push_back(x.key);
    view_history_.merge(keys);
    for (std::size_t j = 0; j < all.size(); ++j) {
      const entry& x = all[j];
      state& s = view_history_.state(static_cast<index>(j));
      if (x.source == 0) {
        const std::size_t e = x.i;
        pair_geometry g;
        pair_contact(e, x_step_.data(), true, g);
        active_contact<D> c{x.key, g.normal, g.point, g.overlap};
        c.shift = image_.shift[pairs_.image[e]];
        view_contacts_.push_back(c);
        view_forces_.push_back(pairs_.force[e]);
        s = pairs_.state[e];
      } else if (x.source == 1) {
        view_contacts_.push_back(block_contacts_[x.i]);
        view_forces_.push_back(x.i < block_force_.size() ? block_force_[x.i] : contact_force<D>{});
        s = block_history_.state(static_cast<index>(x.i));
      } else {
        s = pending_bonds_.state(static_cast<index>(x.i));
      }
    }
  }

  double dt_ = 0.0;
  double kick_ = 0.5;  // the first step starts from rest
  bool detected_ = false;
  long version_ = 0;
  long rebuilds_ = 0;
  long sorts_ = 0;
  std::vector<index> ids_;  // see particle_ids()
  contact_table<params> table_;
  std::vector<std::array<index, D + 1>> cells_;
  std::vector<int> cell_material_;
  std::vector<facet<D>> facets_;
  std::vector<aabb<D>> boxes_;
  candidate_pairs<D> candidates_;
  std::vector<particle_block_contact<D>> block_hits_;
  periodic_images<D> images_;
  periodic_image_table<D> image_;
  std::vector<periodic_pair<D>> pair_candidates_;
  pair_contact_list<D, state> pairs_, spare_;
  std::vector<active_contact<D>> block_contacts_;
  std::vector<contact_force<D>> block_force_;
  std::vector<contact_key> block_keys_;
  contact_history<state> block_history_;
  contact_history<state> pending_bonds_;
  std::vector<vec<D>> x_step_;  // positions of the last contact evaluation (for the views)
  using packed_ball = Eigen::Matrix<double, D + 1, 1>;
  std::vector<packed_ball> centre_radius_;  // x and r of every particle, packed (pair_forces)
  mutable long view_version_ = -1;
  mutable std::vector<active_contact<D>> view_contacts_;
  mutable std::vector<contact_force<D>> view_forces_;
  mutable contact_history<state> view_history_;
};

}  // namespace bpcm
