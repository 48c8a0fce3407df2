#pragma once
/// \file
/// `bpcm::model<Config>`: blocks and particles together, composed at compile time from one
/// policy per role (docs/architecture.md). The configuration names the dimension, the element, the
/// block law, the contact law and the generation strategy; the broad phase (default `pocm`) and the
/// damping (default `no_damping`) are optional:
///
///     struct my_model {
///       static constexpr int dim = 2;
///       using element = bpcm::tri3;
///       using block_law = bpcm::mohr_coulomb_softening;
///       using contact_law = bpcm::brittle_mohr_coulomb;
///       using generation = bpcm::single_particle;
///     };
///     bpcm::model<my_model> m;
///
/// One step (data flows down this list):
///  1. detect at x^n: particle pairs, particle–block contacts (one per particle and cell, on the
///     closest feature), block–block contacts by semi-springs (and semi-edges in 3D) between
///     different bodies and across faces opened by deleted elements; merge the contact history;
///  2. forces: element stresses and internal forces, gravity, every contact through the contact
///     law, spread on particles and block nodes so that momentum is conserved;
///  3. integrate: leap-frog for block nodes and particles (angle or quaternion for rotation);
///  4. replace: every element whose cohesion or tensile strength has reached zero is deleted and
///     the generation policy puts particles in its place (couple/replacement.hpp); their first
///     contacts inherit the element's strength and its stress (Eq. 30).
/// Every loop runs in a fixed order, so a run is bit-identical when repeated with the same seed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/block/block_system.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/config.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/couple/replacement.hpp"
#include "bpcm/couple/semi_spring.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/particle_block.hpp"
#include "bpcm/detect/particle_pair.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/detect/verlet.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/contact_history.hpp"
#include "bpcm/solve/damping.hpp"
#include "bpcm/solve/parallel.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/particle_phase.hpp"
#include "bpcm/solve/time_step.hpp"

namespace bpcm {

namespace detail {
template <class C>
struct broad_phase_of {
  using type = pocm;
};
template <class C>
requires requires {
  typename C::broad_phase;
}
struct broad_phase_of<C> {
  using type = typename C::broad_phase;
};
template <class C>
struct damping_of {
  using type = no_damping;
};
template <class C>
requires requires {
  typename C::damping;
}
struct damping_of<C> {
  using type = typename C::damping;
};
}  // namespace detail

/// Run-time settings of a model (the policies are compile-time).
struct model_settings {
  double contact_tolerance = 0.0;  ///< paper Eq. 2
  double element_safety = 0.5;     ///< fraction of the element Courant limit (docs/theory.md §2.3)
  double contact_safety = 0.2;     ///< fraction of the contact spring limit
  double semi_spring_indent = 0.05;  ///< η: semi-springs sit at v + η(c − v)
  double block_penalty = 1.0;        ///< κ in k_n = κ E/h for block–block springs
  /// Verlet skin (m) of the broad phase: candidates found with margin tolerance + skin are
  /// reused until a particle, a block node or a semi-spring point moved more than skin/2, and
  /// cut down every step to the exact candidates of a fresh broad phase (detect/verlet.hpp), so
  /// it changes the speed only, never a result. 0: a full broad phase every step. Worth it when
  /// things move slowly against the particle size: about a quarter of the mean radius.
  double verlet_skin = 0.0;
  /// Work unit of the threads in the particle phase (particle_phase::particles_per_chunk):
  /// results do not depend on the thread count, but another value reorders some force sums.
  std::size_t particles_per_chunk = 2048;
  bool lock_rotation = false;     ///< particles translate only
  bool replacement = true;        ///< delete failed elements and generate particles
  bool bond_new_contacts = true;  ///< first contacts of generated particles are bonded
  int retime_interval = 100;      ///< steps between re-estimates of the stable step
};

/// What one replacement did (for monitors and tests).
struct replacement_record {
  double time;
  index element;
  index first_particle;
  index particle_count;
  /// Spring energy F²/2k that the Eq. 30 preload put into the first contacts of its particles
  /// (a contact between two elements replaced together counts half for each); set when the
  /// contacts are found, at the next step's detection (solve/energy.hpp books it).
  double preload_energy = 0.0;
};

template <class Config>
class model {
  static_assert(check_config<Config>());
  // io/checkpoint.hpp saves and restores every member that carries state, private ones included:
  // a member added here that survives a step must be added there too.
  friend struct checkpoint_access;

 public:
  static constexpr int D = Config::dim;
  using element_type = typename Config::element;
  using block_law_type = typename Config::block_law;
  using contact_law_type = typename Config::contact_law;
  using generation_type = typename Config::generation;
  using broad_phase_type = typename detail::broad_phase_of<Config>::type;
  using damping_type = typename detail::damping_of<Config>::type;
  using params = typename contact_law_type::params;
  using state = typename contact_law_type::template state<D>;
  static_assert(broad_phase<broad_phase_type, D>,
                "bpcm: Config::broad_phase does not model bpcm::broad_phase for Config::dim");

  block_system<element_type, block_law_type, damping_type> blocks;
  particle_store<D> particles;
  std::vector<vec<D>> particle_x0;     ///< where each particle started (for displacements)
  std::vector<index> particle_origin;  ///< the element a particle came from, or no_index
  model_settings settings;
  typename generation_type::params generation_params{};
  std::mt19937_64 rng;
  std::vector<replacement_record> replacements;
  double time = 0.0;
  long long step_count = 0;

  explicit model(std::uint64_t seed = 1, damping_type damping = damping_type{})
      : blocks(damping), rng(seed) {}

  // ---- building the scene ----

  /// Adds a block body from a mesh; `contact_material` indexes the contact parameter table for
  /// the contacts of this body and of the particles that replace its elements.
  index add_block(const simplex_mesh<D>& mesh, const block_material<block_law_type>& material,
                  int contact_material) {
    require(contact_material >= 0, "add_block: contact material id must be >= 0, got ",
            contact_material);
    const index body = blocks.add_body(mesh, material);
    body_material_.push_back(contact_material);
    topology_changed_ = true;
    return body;
  }

  /// Fixes every node of `body` (a rigid bed or boundary).
  void fix_body(index body) {
    const auto& b = blocks.bodies.at(body);
    for (index n = b.first_node; n < b.first_node + b.node_count; ++n) blocks.nodes.prescribe(n);
  }

  index add_particle(const vec<D>& centre, double radius, double density, int contact_material) {
    const index i = particles.add(centre, radius, density, contact_material);
    particle_x0.push_back(centre);
    particle_origin.push_back(no_index);
    return i;
  }

  /// Contact parameters between contact materials a and b (symmetric).
  void set_contact(int a, int b, const params& p) { phase_.set_contact(a, b, p); }

  const params& contact_params(int a, int b) const { return phase_.contact_params(a, b); }

  /// Bonds particles a and b with the strengths of their contact parameters.
  void bond(index a, index b) requires bonding_contact_law<contact_law_type, D> {
    phase_.bond(particles, a, b);
  }

  /// Bonds the interface between bodies a and b (a cemented joint): the block–block contacts
  /// between them that the next detection finds start bonded with the tension and cohesion of
  /// their contact parameters (Eqs. 19–21 on each semi-spring's area). Contacts that form later,
  /// and those of a bond that broke, are frictional: the bond is brittle.
  void bond_bodies(index a, index b) requires bonding_contact_law<contact_law_type, D> {
    const index n = static_cast<index>(blocks.bodies.size());
    require(a >= 0 && b >= 0 && a < n && b < n && a != b, "bond_bodies: bad body pair (", a, ", ",
            b, ") for ", n, " bodies");
    bonded_bodies_.push_back({std::min(a, b), std::max(a, b)});
  }

  void set_gravity(const vec<D>& g) {
    require(g.allFinite(), "gravity must be finite, got (", g.transpose(), ")");
    gravity_ = g;
    blocks.gravity = g;
  }
  const vec<D>& gravity() const { return gravity_; }

  // ---- time step ----

  /// The stable step: element_safety × the element Courant limit, and contact_safety × the
  /// spring limit of every contact (particles and block nodes, docs/theory.md §2.3).
  double stable_time_step() {
    detect();
    double dt = std::numeric_limits<double>::infinity();
    if (blocks.elements.size() > 0) dt = settings.element_safety * blocks.critical_time_step();
    dt = std::min(dt, settings.contact_safety * contact_time_step());
    require(std::isfinite(dt) && dt > 0.0,
            "no stable time step: the model has no live element and no particle with contact "
            "parameters (add blocks or call set_contact)");
    return dt;
  }

  /// Uses stable_time_step(), re-estimated every `retime_interval` steps and after each
  /// replacement.
  void use_stable_time_step() {
    auto_step_ = true;
    dt_ = stable_time_step();
  }

  /// A user time step; one above the stable estimate is rejected unless `force`.
  void set_time_step(double dt, bool force = false) {
    require(std::isfinite(dt) && dt > 0.0, "time step must be positive, got ", dt);
    if (!force) {
      const double crit = critical_time_step();
      require(dt <= crit, "time step ", dt, " s exceeds the stable limit ", crit,
              " s (element Courant and contact springs, docs/theory.md §2.3); use a smaller step "
              "or force it");
    }
    auto_step_ = false;
    dt_ = dt;
  }
  double time_step() const { return dt_; }

  /// The stability limit itself: the element Courant limit and the contact spring limit, without
  /// the safety factors.
  double critical_time_step() {
    detect();
    double crit = contact_time_step();
    if (blocks.elements.size() > 0) crit = std::min(crit, blocks.critical_time_step());
    return crit;
  }

  // ---- stepping ----

  void step() { step_with(blocks.damping); }

  /// One step with another damping policy for nodes and particles (e.g. local damping while a
  /// scene settles under gravity).
  template <damping_policy Damp>
  void step_with(const Damp& damp) {
    if (dt_ <= 0.0) use_stable_time_step();
    if (auto_step_ && settings.retime_interval > 0 && step_count > 0 &&
        step_count % settings.retime_interval == 0)
      dt_ = stable_time_step();
    detect();
    // 2. forces
    blocks.clear_forces();
    blocks.add_internal_forces(dt_);
    blocks.add_gravity();
    // The particle phase sets every particle's force to its weight and adds all particle
    // contacts, with the replacement screen on the fresh ones (start_unloaded).
    phase_.forces(scene(), gravity_, dt_, damp, replacement_screen{this});
    block_contact_forces(damp);
    // 3. integrate (the first step from rest is a half kick, so s = at²/2 exactly)
    leapfrog_nodes(blocks.nodes, damp, dt_, kick_);
    leapfrog_particles<D>(particles, dt_, damp, settings.lock_rotation, kick_);
    kick_ = 1.0;
    time += dt_;
    blocks.time = time;
    ++step_count;
    // 4. replace
    if (settings.replacement && replace_failed_elements() > 0 && auto_step_)
      dt_ = stable_time_step();
  }

  /// Lets the scene settle into its contacts before the clock starts: `duration` seconds of
  /// steps with local damping α (docs/theory.md §2.2), then every free velocity is set to zero. The
  /// contact forces and stresses built up are kept; `time` is not advanced. A body "placed at
  /// rest" is loaded this way without the bouncing that a sudden gravity load starts.
  void settle(double duration, double alpha = 0.8) {
    require(duration >= 0.0, "settle duration must be >= 0, got ", duration);
    if (dt_ <= 0.0) use_stable_time_step();
    const double t0 = time;
    const long long s0 = step_count;
    const local_damping damping(alpha);
    const auto steps = static_cast<long long>(std::ceil(duration / dt_));
    for (long long s = 0; s < steps; ++s) step_with(damping);
    time = t0;
    blocks.time = t0;
    step_count = s0;
    for (index i = 0; i < blocks.nodes.size(); ++i)
      for (int k = 0; k < D; ++k)
        if (!blocks.nodes.is_fixed(i, k)) blocks.nodes.v[i][k] = 0.0;
    for (index i = 0; i < particles.size(); ++i) {
      if (particles.fixed[i]) continue;
      particles.v[i].setZero();
      particles.w[i] = dimension<D>::zero_angular();
    }
    kick_ = 0.5;
  }

  /// Steps until `t_end`; after every step each observer is called as `obs(*this)`.
  template <class... Observers>
  void run_until(double t_end, Observers&&... observers) {
    if (dt_ <= 0.0) use_stable_time_step();
    while (time < t_end - 0.5 * dt_) {
      step();
      (observers(*this), ...);
    }
  }

  // ---- replacement ----

  /// Deletes every live element whose cohesion or tensile strength has reached zero and
  /// generates its particles; returns how many elements were replaced.
  index replace_failed_elements() {
    index count = 0;
    for (index e = 0; e < blocks.elements.size(); ++e) {
      if (!blocks.elements.alive[e]) continue;
      if (blocks.cohesion(e) > 0.0 && blocks.tensile_strength(e) > 0.0) continue;
      replace(e);
      ++count;
    }
    return count;
  }

  /// Replaces element e by particles now (whatever its strength).
  void replace(index e) {
    require(e >= 0 && e < blocks.elements.size() && blocks.elements.alive[e], "replace: element ",
            e, " is not a live element");
    count_live_incidence();
    element_snapshot<D> snap = snapshot_of(e);
    const auto& conn = blocks.elements.nodes[e];
    const auto& material = blocks.material_of(e);
    const double volume = element_type::signed_measure(blocks.coordinates(e));
    // The element's lumped mass is ρ V0 / (D + 1) on each node (mass does not change with
    // deformation), so the same amount leaves them.
    snap.mass = material.density * blocks.elements.volume0[e];
    snap.stress = blocks.elements.stress[e];
    require(volume > 0.0, "replace: element ", e, " is inverted (signed measure ", volume, ")");
    spawned_.clear();
    generation_type::generate(generation_params, snap, rng, spawned_);
    const int cmat = body_material_[blocks.elements.body[e]];
    const index first = particles.size();
    for (const auto& s : spawned_) {
      const index i = particles.add(s.x, s.radius, material.density, cmat);
      particles.m[i] = s.mass;  // Eq. 23: exact shares of the element's mass
      particles.inertia[i] = dimension<D>::inertia_factor * s.mass * s.radius * s.radius;
      particles.v[i] = s.v;
      particles.w[i] = s.omega;
      particle_x0.push_back(s.x);
      particle_origin.push_back(e);
      pending_stress_.push_back({i, s.stress});
    }
    const double share = snap.mass / (D + 1);
    blocks.elements.alive[e] = 0;
    for (index n : conn) {
      blocks.nodes.m[n] -= share;
      if (--live_incidence_[n] == 0) {
        // A node with no live element left leaves the integration.
        blocks.nodes.m[n] = 0.0;
        blocks.nodes.prescribe(n, vec<D>::Zero());
      }
    }
    replacements.push_back({time, e, first, static_cast<index>(spawned_.size()), 0.0});
    topology_changed_ = true;
  }

  // ---- observation ----

  /// Particle contacts of the last step (pairs and particle–block, in key order), their forces
  /// and states (the history also holds bonds waiting for the next rebuild): the particle
  /// phase's views, as dem_system has them.
  using particle_contact = active_contact<D>;
  const std::vector<particle_contact>& contacts() const { return phase_.contacts(); }
  const std::vector<contact_force<D>>& contact_forces() const { return phase_.contact_forces(); }
  const contact_history<state>& history() const { return phase_.history(); }
  /// Block–block contacts (semi-springs and semi-edges) of the last detection.
  const std::vector<block_contact<D>>& block_contacts() const { return block_contacts_; }
  const std::vector<facet<D>>& facets() const { return facets_; }

  double total_mass() const {
    double m = 0.0;
    for (double mi : blocks.nodes.m) m += mi;
    for (double mi : particles.m) m += mi;
    return m;
  }
  /// Momentum of the free degrees of freedom (block nodes and particles).
  vec<D> momentum() const {
    vec<D> p = vec<D>::Zero();
    for (index i = 0; i < blocks.nodes.size(); ++i) p += blocks.nodes.m[i] * blocks.nodes.v[i];
    for (index i = 0; i < particles.size(); ++i) p += particles.m[i] * particles.v[i];
    return p;
  }
  double kinetic_energy() const {
    double e = particles.kinetic_energy();
    for (index i = 0; i < blocks.nodes.size(); ++i)
      e += 0.5 * blocks.nodes.m[i] * blocks.nodes.v[i].squaredNorm();
    return e;
  }
  /// Broad-phase runs so far for the particles (one per detection without a Verlet skin) and
  /// for the block semi-springs.
  long long particle_broad_phase_runs() const { return phase_.rebuilds(); }
  long long spring_broad_phase_runs() const { return spring_cache_.rebuilds; }
  index live_elements() const {
    index n = 0;
    for (auto a : blocks.elements.alive) n += a ? 1 : 0;
    return n;
  }

 private:
  // ---- detection ----

  /// Broad-phase candidates kept between rebuilds of the Verlet skin.
  struct candidate_cache {
    candidate_pairs<D> pairs;   ///< found with margin + skin
    std::vector<double> radii;  ///< the radii they were found with
    std::vector<aabb<D>> boxes;
    long long rebuilds = 0;  ///< broad-phase runs so far
  };

  void refresh_topology() {
    // Facets a replacement freed: those new since the last refresh (ids cell·(D+1) + local side).
    std::vector<index> before;
    if (!pending_stress_.empty())
      for (std::size_t f = 0; f < facets_.size(); ++f) before.push_back(facet_id(f));
    std::sort(before.begin(), before.end());
    const index ne = blocks.elements.size();
    std::vector<std::array<index, D + 1>> cells(static_cast<std::size_t>(ne));
    std::vector<char> alive(static_cast<std::size_t>(ne));
    cell_body_.resize(static_cast<std::size_t>(ne));
    cell_material_.resize(static_cast<std::size_t>(ne));
    for (index e = 0; e < ne; ++e) {
      cells[e] = blocks.elements.nodes[e];
      alive[e] = blocks.elements.alive[e] ? 1 : 0;
      cell_body_[e] = static_cast<int>(blocks.elements.body[e]);
      cell_material_[e] = body_material_[blocks.elements.body[e]];
    }
    facets_ = free_facets<D>(blocks.nodes.x, cells, &alive);
    facet_local_.resize(facets_.size());
    for (std::size_t f = 0; f < facets_.size(); ++f) {
      const auto& conn = cells[facets_[f].cell];
      for (int k = 0; k <= D; ++k)
        if (std::find(facets_[f].nodes.begin(), facets_[f].nodes.end(), conn[k]) ==
            facets_[f].nodes.end())
          facet_local_[f] = k;
    }
    freed_.assign(facets_.size(), 0);
    if (!pending_stress_.empty())
      for (std::size_t f = 0; f < facets_.size(); ++f)
        freed_[f] = std::binary_search(before.begin(), before.end(), facet_id(f)) ? 0 : 1;
    springs_ = make_semi_springs<D>(blocks.nodes.x, facets_, settings.semi_spring_indent);
    count_live_incidence();
    topology_changed_ = false;
  }

  /// How many live elements use each node (a node that drops to none leaves the integration).
  void count_live_incidence() {
    if (live_incidence_.size() == static_cast<std::size_t>(blocks.nodes.size())) return;
    live_incidence_.assign(static_cast<std::size_t>(blocks.nodes.size()), 0);
    for (index e = 0; e < blocks.elements.size(); ++e)
      if (blocks.elements.alive[e])
        for (index n : blocks.elements.nodes[e]) ++live_incidence_[n];
  }

  /// Whether facet f was freed by the replacements of the last step; set by refresh_topology
  /// and cleared at the end of the detection that follows it.
  bool freed_facet(index f) const { return f < static_cast<index>(freed_.size()) && freed_[f]; }

  /// A fresh contact found deeper than `stale_overlap` × its size (the smaller particle radius,
  /// or the mother facet's size h for block–block contacts) did not start with this step: a
  /// first touch closes by v Δt, a small fraction of a percent of the size at a stable step, and
  /// a contact that moves on to the next facet or cell carries only the equilibrium overlap F/k,
  /// smaller still. Such overlaps come from changes of geometry: a particle generated by
  /// replacement reaches beyond its element's sides (Eq. 22's radii need not fit the inscribed
  /// ball, and its first contacts start stress-free, so moving on to the next cell finds that
  /// overlap again), a side freed by replacement finds an earlier replacement's particles or
  /// another block already across it. These contacts start from zero force and load by the
  /// relative motion from then on: counting the overlap they were found with at full stiffness
  /// would release energy the element never had. Particle contacts are screened only where
  /// replacement is involved (a packing's initial overlaps are the user's).
  void start_unloaded(state& s) const {
    if constexpr (requires {
                    bool(s.started);
                    contact_law_type::template preload<D>(s, 0.0, vec<D>());
                  })
      if (!s.started) contact_law_type::template preload<D>(s, 0.0, vec<D>::Zero());
  }

  /// A stable id of facet f: (cell, local facet).
  index facet_id(std::size_t f) const {
    return facets_[f].cell * (D + 1) + static_cast<index>(facet_local_[f]);
  }

  /// The candidates a fresh `broad.find(centres, radii, boxes_, margin, out)` gives, through
  /// the Verlet skin (settings.verlet_skin > 0): `cache` holds the candidates found with margin
  /// + skin where `skin` last recorded the centres and block nodes; while none of them has moved
  /// more than skin/2 (and the radii and facets are those of the cache) every pair that the box
  /// test at `margin` passes now is in the cache (detect/verlet.hpp), so keeping the cached pairs
  /// that pass it gives exactly the broad phase's list, in its sorted order. The narrow phase
  /// and everything after it therefore see the same candidates whatever the skin.
  void find_candidates(broad_phase_type& broad, verlet_skin<D>& skin, candidate_cache& cache,
                       span_of<vec<D>> centres, span_of<double> radii, double margin,
                       candidate_pairs<D>& out) {
    const double s = settings.verlet_skin;
    require(std::isfinite(s) && s >= 0.0, "model: verlet_skin must be >= 0, got ", s);
    if (s == 0.0) {
      broad.find(centres, radii, span_of<aabb<D>>(boxes_), margin, out);
      ++cache.rebuilds;
      return;
    }
    if (skin.skin() != s) skin = verlet_skin<D>(s);
    if (skin.needs_rebuild(centres, span_of<vec<D>>(blocks.nodes.x)) ||
        !std::equal(radii.begin(), radii.end(), cache.radii.begin(), cache.radii.end())) {
      broad.find(centres, radii, span_of<aabb<D>>(boxes_), skin.margin(margin), cache.pairs);
      skin.rebuilt(centres, span_of<vec<D>>(blocks.nodes.x));
      cache.radii.assign(radii.begin(), radii.end());
      ++cache.rebuilds;
    }
    // The box test of the broad-phase contract (detect/candidates.hpp) at the current positions.
    cache.boxes.resize(centres.size());
    for (std::size_t i = 0; i < centres.size(); ++i)
      cache.boxes[i] = particle_box<D>(centres[i], radii[i], margin);
    out.clear();
    for (const auto& [a, b] : cache.pairs.particle_particle)
      if (cache.boxes[a].overlaps(cache.boxes[b])) out.particle_particle.emplace_back(a, b);
    for (const auto& [a, f] : cache.pairs.particle_facet)
      if (cache.boxes[a].overlaps(boxes_[f])) out.particle_facet.emplace_back(a, f);
  }

  /// Whether facets_ is the facet list the semi-spring candidates were built on (a
  /// replacement, or a checkpoint read into this model, changes it); if not, they are rebuilt.
  void check_cached_facets() {
    const bool same = std::equal(facets_.begin(), facets_.end(), cached_facets_.begin(),
                                 cached_facets_.end(), [](const facet<D>& x, const facet<D>& y) {
                                   return x.cell == y.cell && x.nodes == y.nodes;
                                 });
    if (same) return;
    spring_skin_.invalidate();
    cached_facets_ = facets_;
  }

  /// After a checkpoint was read into this model: the per-cell contact materials and the
  /// particle contact states (the candidates are rebuilt at the next step).
  void restored(const contact_history<state>& particle_history) {
    cell_material_.resize(cell_body_.size());
    for (std::size_t e = 0; e < cell_body_.size(); ++e)
      cell_material_[e] = body_material_[static_cast<std::size_t>(cell_body_[e])];
    freed_.clear();
    phase_.restore(particle_history);
  }

  /// What the particle phase acts on.
  particle_scene<D> scene() { return {particles, blocks.nodes, facets_, cell_material_}; }

  /// The run-time settings the particle phase takes from model_settings.
  void configure_phase() {
    const double s = settings.verlet_skin;
    require(std::isfinite(s) && s >= 0.0, "model: verlet_skin must be >= 0, got ", s);
    if (phase_.skin.skin() != s) phase_.skin = verlet_skin<D>(s);
    phase_.contact_tolerance = settings.contact_tolerance;
    require(settings.particles_per_chunk > 0, "model: particles_per_chunk must be > 0, got ",
            settings.particles_per_chunk);
    phase_.particles_per_chunk = settings.particles_per_chunk;
  }

  /// Detection before the forces: the facets after replacements, the Eq. 30 initialisation of
  /// the first contacts of generated particles, and the block–block contacts. The particle
  /// contacts themselves are found by the particle phase inside its force pass.
  void detect() {
    if (topology_changed_) {
      refresh_topology();
      phase_.invalidate();
    }
    configure_phase();
    facet_boxes<D>(blocks.nodes.x, facets_, boxes_);
    if (settings.verlet_skin > 0.0) check_cached_facets();
    // After a replacement: the contacts now, screened (freed facets are screened here only),
    // and the first contacts of the generated particles initialised.
    if (!pending_stress_.empty() || !freed_.empty()) {
      phase_.detect(scene(), replacement_screen{this});
      if (!pending_stress_.empty()) initialise_generated_contacts();
    }
    freed_.clear();
    detect_blocks();
  }

  /// The screen of the particle phase's force pass: a fresh contact of a generated particle,
  /// or of a facet freed by the last replacements, found deeper than stale_overlap × its size
  /// starts unloaded (see start_unloaded).
  struct replacement_screen {
    static constexpr bool active = requires(state st) {
      bool(st.started);
      contact_law_type::template preload<D>(st, 0.0, vec<D>());
    };
    const model* m;
    void pair(index a, index b, double overlap, state& st) const {
      if constexpr (active) {
        if (st.started) return;
        if (m->particle_origin[a] == no_index && m->particle_origin[b] == no_index) return;
        if (overlap > stale_overlap * std::min(m->particles.r[a], m->particles.r[b]))
          m->start_unloaded(st);
      }
    }
    void block(index p, index facet, double overlap, state& st) const {
      if constexpr (active) {
        if (st.started) return;
        if (m->particle_origin[p] == no_index && !m->freed_facet(facet)) return;
        if (overlap > stale_overlap * m->particles.r[p]) m->start_unloaded(st);
      }
    }
  };

  /// The first contacts of particles generated by the last replacements: bonded with the
  /// element's strength (if the law bonds and settings.bond_new_contacts), and, for the contacts
  /// that cross the element's boundary, loaded with the element's stress by Eq. 30, F = A_c σ n,
  /// so the released stress is not lost in one step.
  ///
  /// The discrete Eq. 30: each boundary contact is assigned to the side of its element that it
  /// crosses (the side nearest its contact point), and the areas A_c of the contacts on one side
  /// are scaled so that they add up to the side's measure. The contacts then pass to the
  /// neighbours exactly the force σ n |side| that the element's nodes passed before, and the
  /// forces on the new particles add up to zero (Σ |side| n = 0 over a closed element): the
  /// replacement neither kicks the neighbours nor the particles. Contacts between particles of
  /// one cluster start stress-free (bonded or not): loading them with A_c σ n as well would give
  /// every particle a net force of order A_c |σ|, as their normals do not close around it, and
  /// throw the cluster apart.
  void initialise_generated_contacts() {
    std::sort(pending_stress_.begin(), pending_stress_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    auto stress_of = [&](index p) -> const voigt* {
      const auto it = std::lower_bound(pending_stress_.begin(), pending_stress_.end(), p,
                                       [](const auto& s, index q) { return s.first < q; });
      return it != pending_stress_.end() && it->first == p ? &it->second : nullptr;
    };
    // One record per (contact, generated side) that crosses the element's boundary.
    struct crossing {
      std::size_t contact;
      index side;  // (element, local side) as element · (D + 1) + side
      const voigt* stress;
      double area;
    };
    // The contacts of generated particles, in key order, with their states (phase_.detect()
    // found them at the current positions).
    std::vector<particle_contact> contacts;
    std::vector<state*> states;
    phase_.visit_contacts(scene(), [&](const particle_contact& c, state& st) {
      const bool pair = c.key.kind == contact_kind::particle_particle;
      if (!stress_of(c.key.a) && !(pair && stress_of(c.key.b))) return;
      contacts.push_back(c);
      states.push_back(&st);
    });
    const auto params_of = [this](const particle_contact& c) -> const params& {
      return phase_.params_of(scene(), c);
    };
    const auto kinematics = [this](const particle_contact& c) {
      return phase_.kinematics(scene(), c, 0.0);
    };
    std::vector<crossing> crossings;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const particle_contact& c = contacts[i];
      const bool pair = c.key.kind == contact_kind::particle_particle;
      const voigt* sa = stress_of(c.key.a);
      const voigt* sb = pair ? stress_of(c.key.b) : nullptr;
      if constexpr (bonding_contact_law<contact_law_type, D>)
        if (settings.bond_new_contacts)
          *states[i] = contact_law_type::template bonded_state<D>(params_of(c));
      const bool internal = sa && sb && particle_origin[c.key.a] == particle_origin[c.key.b];
      if (internal) continue;
      const double area = equivalent_area<D>(kinematics(c));
      for (const auto& [p, s] : {std::pair{c.key.a, sa}, std::pair{c.key.b, sb}}) {
        if (!s) continue;
        const index e = particle_origin[p];
        crossings.push_back({i, e * (D + 1) + crossed_side(e, c.point), s, area});
      }
    }
    if constexpr (requires(state s) { contact_law_type::template preload<D>(s, 0.0, vec<D>()); }) {
      // Σ A_c per side, then each contact's share of its side's measure.
      std::vector<std::pair<index, double>> sum;
      for (const auto& x : crossings) sum.push_back({x.side, x.area});
      std::sort(sum.begin(), sum.end());
      std::vector<std::pair<index, double>> total;
      for (const auto& [side, a] : sum)
        if (!total.empty() && total.back().first == side)
          total.back().second += a;
        else
          total.push_back({side, a});
      auto total_of = [&](index side) {
        return std::lower_bound(total.begin(), total.end(), std::pair{side, -1.0})->second;
      };
      // A contact between particles of two elements replaced together takes the mean of the
      // two sides' tractions; records of one contact are adjacent.
      for (std::size_t r = 0; r < crossings.size();) {
        const std::size_t i = crossings[r].contact;
        const particle_contact& c = contacts[i];
        vec<D> t = vec<D>::Zero();
        int n = 0;
        const std::size_t first_record = r;
        for (; r < crossings.size() && crossings[r].contact == i; ++r, ++n) {
          const crossing& x = crossings[r];
          const index e = x.side / (D + 1);
          const double side = snapshot_of(e).facet_measure(static_cast<int>(x.side % (D + 1)));
          // Force on body 2 across the contact plane of normal n (body 1 → body 2): −A σ n.
          t -= x.area / total_of(x.side) * side * traction<D>(*x.stress, c.normal);
        }
        t /= n;
        const double fn = t.dot(c.normal);  // positive in compression
        contact_law_type::template preload<D>(*states[i], fn, (t - fn * c.normal).eval());
        {
          const auto k = contact_law_type::template stiffness<D>(params_of(c), kinematics(c));
          const double ft2 = (t - fn * c.normal).squaredNorm();
          const double energy =
              0.5 * fn * fn / k.normal + (k.tangential > 0.0 ? 0.5 * ft2 / k.tangential : 0.0);
          for (std::size_t x = first_record; x < r; ++x)
            book_preload(crossings[x].side / (D + 1), energy / n);
        }
      }
    }
    pending_stress_.clear();
  }

  /// Adds preload spring energy to the replacement record of element e (the latest ones first:
  /// the contacts are preloaded at the detection after the replacement).
  void book_preload(index e, double energy) {
    for (std::size_t k = replacements.size(); k-- > 0;)
      if (replacements[k].element == e) {
        replacements[k].preload_energy += energy;
        return;
      }
  }

  /// The element's nodes and velocities now (its geometry for replacement and Eq. 30).
  element_snapshot<D> snapshot_of(index e) const {
    element_snapshot<D> snap;
    snap.element = e;
    const auto& conn = blocks.elements.nodes[e];
    for (int k = 0; k <= D; ++k) {
      snap.x[k] = blocks.nodes.x[conn[k]];
      snap.v[k] = blocks.nodes.v[conn[k]];
    }
    return snap;
  }

  /// The side (local facet, opposite that node) of element e that point p lies nearest to,
  /// measured outwards from its plane.
  index crossed_side(index e, const vec<D>& p) const {
    const element_snapshot<D> snap = snapshot_of(e);
    index best = 0;
    double excess = -std::numeric_limits<double>::infinity();
    for (int f = 0; f <= D; ++f) {
      const auto [n, offset] = snap.facet_plane(f);
      if (n.dot(p) - offset > excess) excess = n.dot(p) - offset, best = f;
    }
    return best;
  }

  void detect_blocks() {
    block_contacts_.clear();
    if (facets_.empty()) return;
    // Semi-spring points as spheres in the same broad phase as the particles. Their radius is
    // half the facet size: it only widens the candidate set (the geometry below decides), and it
    // keeps a cell-mapping grid at the scale of the facets.
    spring_x_.resize(springs_.size());
    spring_r_.resize(springs_.size());
    for (std::size_t s = 0; s < springs_.size(); ++s) {
      const facet<D>& f = facets_[springs_[s].facet];
      spring_x_[s] = facet_point<D>(blocks.nodes.x, f, springs_[s].weights);
      spring_r_[s] = 0.5 * std::pow(springs_[s].area * D, 1.0 / std::max(D - 1, 1));
    }
    const double reach = std::max(settings.contact_tolerance, 0.0);
    find_candidates(spring_broad_, spring_skin_, spring_cache_, span_of<vec<D>>(spring_x_),
                    span_of<double>(spring_r_), reach, spring_candidates_);
    semi_spring_contacts<D>(blocks.nodes.x, facets_, cell_body_, springs_,
                            spring_candidates_.particle_facet, settings.contact_tolerance,
                            std::numeric_limits<double>::infinity(), block_contacts_);
    if constexpr (D == 3) {
      facet_pairs_.clear();
      for (const auto& [s, f] : spring_candidates_.particle_facet)
        facet_pairs_.emplace_back(springs_[s].facet, f);
      std::sort(facet_pairs_.begin(), facet_pairs_.end());
      facet_pairs_.erase(std::unique(facet_pairs_.begin(), facet_pairs_.end()), facet_pairs_.end());
      semi_edge_contacts(blocks.nodes.x, facets_, cell_body_, facet_pairs_,
                         settings.semi_spring_indent, settings.contact_tolerance,
                         std::numeric_limits<double>::infinity(), block_contacts_);
    }
    // Drop contacts deeper than half the mother facet size (a spring that crossed to the far
    // side of a thin son body) and key the rest.
    block_keys_.clear();
    std::vector<std::pair<contact_key, std::size_t>> order;
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const auto& c = block_contacts_[i];
      if (-c.hit.gap > 0.5 * son_altitude(static_cast<std::size_t>(c.son_facet))) continue;
      const index mother = facet_id(static_cast<std::size_t>(c.mother_facet));
      const index son = facet_id(static_cast<std::size_t>(c.son_facet));
      index a;
      contact_kind kind;
      if (c.spring != no_index) {
        a = mother * D + (c.spring - springs_first(c.mother_facet));
        kind = contact_kind::block_block;
      } else {
        a = mother;
        kind = contact_kind::block_edge;
      }
      order.push_back({{a, son, kind}, i});
    }
    std::sort(order.begin(), order.end());
    // Several semi-edges of one facet pair share a key: keep the deepest.
    std::vector<block_contact<D>> sorted;
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (!block_keys_.empty() && block_keys_.back() == order[i].first) {
        if (block_contacts_[order[i].second].hit.gap < sorted.back().hit.gap)
          sorted.back() = block_contacts_[order[i].second];
        continue;
      }
      block_keys_.push_back(order[i].first);
      sorted.push_back(block_contacts_[order[i].second]);
    }
    block_contacts_.swap(sorted);
    block_history_.merge(block_keys_);
    if constexpr (bonding_contact_law<contact_law_type, D>) bond_first_block_contacts();
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const block_contact<D>& c = block_contacts_[i];
      const double h = D == 2
                           ? facet_measure<D>(blocks.nodes.x, facets_[c.mother_facet])
                           : std::sqrt(facet_measure<D>(blocks.nodes.x, facets_[c.mother_facet]));
      if (-c.hit.gap > stale_overlap * h)
        start_unloaded(block_history_.state(static_cast<index>(i)));
    }
  }

  /// Makes the new contacts between body pairs named by bond_bodies() bonded, once.
  void bond_first_block_contacts() {
    if (bonded_bodies_.empty()) return;
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const block_contact<D>& c = block_contacts_[i];
      const index ma = blocks.elements.body[facets_[c.mother_facet].cell];
      const index sb = blocks.elements.body[facets_[c.son_facet].cell];
      const std::pair<index, index> pair{std::min(ma, sb), std::max(ma, sb)};
      if (std::find(bonded_bodies_.begin(), bonded_bodies_.end(), pair) == bonded_bodies_.end())
        continue;
      state& s = block_history_.state(static_cast<index>(i));
      if constexpr (requires { bool(s.started); })
        if (s.started) continue;  // already loaded: bond_bodies() came after it formed
      s = contact_law_type::template bonded_state<D>(
          contact_params(body_material_[ma], body_material_[sb]));
    }
    bonded_bodies_.clear();
  }

  /// Height of the son cell over its facet f: the distance from the cell's opposite node to the
  /// facet plane.
  double son_altitude(std::size_t f) const {
    const facet<D>& fc = facets_[f];
    const vec<D>& opposite = blocks.nodes.x[blocks.elements.nodes[fc.cell][facet_local_[f]]];
    return std::abs(
        (opposite - blocks.nodes.x[fc.nodes[0]]).dot(facet_normal<D>(blocks.nodes.x, fc)));
  }

  /// Semi-springs are made facet by facet, D per facet.
  index springs_first(index facet) const { return facet * D; }

  // ---- forces ----

  /// Kinematics of a block–block contact: body 1 is the son (target) facet, body 2 the mother's
  /// semi-spring or semi-edge; the spring has the tributary area A_s and the length h/κ, with h
  /// the mother facet's size (its length in 2D, the square root of its area in 3D).
  contact_kinematics<D> block_kinematics(const block_contact<D>& c, double dt) const {
    const facet<D>& mother = facets_[c.mother_facet];
    const facet<D>& son = facets_[c.son_facet];
    vec<D> vm = vec<D>::Zero(), vs = vec<D>::Zero();
    double mm = 0.0, ms = 0.0;
    for (int k = 0; k < D; ++k) {
      vm += c.hit.mother_weights[k] * blocks.nodes.v[mother.nodes[k]];
      vs += c.hit.target_weights[k] * blocks.nodes.v[son.nodes[k]];
      mm += c.hit.mother_weights[k] * blocks.nodes.m[mother.nodes[k]];
      ms += c.hit.target_weights[k] * blocks.nodes.m[son.nodes[k]];
    }
    contact_kinematics<D> k;
    k.kind = contact_kind::block_block;
    k.normal = c.hit.normal;
    k.overlap = -c.hit.gap;
    k.du = (vm - vs) * dt;
    k.dt = dt;
    const double h = D == 2 ? facet_measure<D>(blocks.nodes.x, mother)
                            : std::sqrt(facet_measure<D>(blocks.nodes.x, mother));
    k.area = c.area;
    k.spring_length = h / settings.block_penalty;
    k.reduced_mass = (mm > 0.0 && ms > 0.0) ? mm * ms / (mm + ms) : std::max(mm, ms);
    return k;
  }

  /// The block–block contacts: kinematics and law for every contact (threads, one slot
  /// each), then the forces on the nodes in contact order (every node's sum in a fixed order).
  template <class Damp>
  void block_contact_forces(const Damp& damp) {
    const auto nc = static_cast<std::ptrdiff_t>(block_contacts_.size());
    block_force_.resize(block_contacts_.size());
    BPCM_PARALLEL_FOR(nc)
    for (std::ptrdiff_t i = 0; i < nc; ++i) {
      const block_contact<D>& c = block_contacts_[static_cast<std::size_t>(i)];
      const facet<D>& mother = facets_[c.mother_facet];
      const facet<D>& son = facets_[c.son_facet];
      const params& p = contact_params(body_material_[blocks.elements.body[mother.cell]],
                                       body_material_[blocks.elements.body[son.cell]]);
      contact_kinematics<D> k = block_kinematics(c, dt_);
      if constexpr (contact_damping_policy<Damp>)
        k.normal_dashpot = damp.normal_dashpot(contact_law_type::template stiffness<D>(p, k).normal,
                                               k.reduced_mass, dt_);
      block_force_[static_cast<std::size_t>(i)] =
          contact_law_type::template force<D>(p, block_history_.state(static_cast<index>(i)), k)
              .force;
    }
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const block_contact<D>& c = block_contacts_[i];
      const facet<D>& mother = facets_[c.mother_facet];
      const facet<D>& son = facets_[c.son_facet];
      const vec<D>& f = block_force_[i];
      for (int j = 0; j < D; ++j) {
        blocks.nodes.f[mother.nodes[j]] += c.hit.mother_weights[j] * f;
        blocks.nodes.f[son.nodes[j]] -= c.hit.target_weights[j] * f;
      }
    }
  }

  /// Spring limit 2/√(max λ) over particles and block nodes (solve/time_step.hpp): the
  /// particle contacts at the current positions and those that may form (the particle phase),
  /// then the block–block springs on the nodes.
  double contact_time_step() {
    const double inf = std::numeric_limits<double>::infinity();
    stable_step_bound bound(static_cast<std::size_t>(particles.size()));
    std::vector<double> node_lambda(static_cast<std::size_t>(blocks.nodes.size()), 0.0);
    phase_.detect(scene());
    phase_.add_springs(scene(), settings.lock_rotation, bound, node_lambda);
    auto node_spring = [&](index n, double w, double k) {
      if (blocks.nodes.m[n] > 0.0 && !blocks.nodes.fully_fixed(n))
        node_lambda[n] += w * k / blocks.nodes.m[n];
    };
    for (std::size_t i = 0; i < block_contacts_.size(); ++i) {
      const auto& c = block_contacts_[i];
      const facet<D>& mother = facets_[c.mother_facet];
      const facet<D>& son = facets_[c.son_facet];
      const params& p = contact_params(body_material_[blocks.elements.body[mother.cell]],
                                       body_material_[blocks.elements.body[son.cell]]);
      const contact_stiffness s =
          contact_law_type::template stiffness<D>(p, block_kinematics(c, 0.0));
      const double k = s.normal + s.tangential;
      for (int j = 0; j < D; ++j) {
        node_spring(mother.nodes[j], 2.0 * c.hit.mother_weights[j], k);
        node_spring(son.nodes[j], 2.0 * c.hit.target_weights[j], k);
      }
    }
    double lambda = 0.0;
    for (double l : node_lambda) lambda = std::max(lambda, l);
    const double nodes_dt = lambda > 0.0 ? 2.0 / std::sqrt(lambda) : inf;
    return std::min(bound.critical(), nodes_dt);
  }

  static constexpr double stale_overlap = 0.01;
  vec<D> gravity_ = vec<D>::Zero();
  double dt_ = 0.0;
  double kick_ = 0.5;  // the first step starts from rest: v^{½} = v^0 + ½Δt a^0
  bool auto_step_ = true;
  bool topology_changed_ = true;
  particle_phase<D, contact_law_type, broad_phase_type> phase_;
  std::vector<int> cell_material_;  // contact material of every cell (the particle phase's)
  std::vector<int> body_material_;
  std::vector<int> cell_body_;
  std::vector<int> live_incidence_;
  std::vector<facet<D>> facets_;
  std::vector<int> facet_local_;
  std::vector<char> freed_;  // per facet: freed by the last replacements (refresh_topology)
  std::vector<aabb<D>> boxes_;
  broad_phase_type spring_broad_;
  candidate_pairs<D> spring_candidates_;
  // The Verlet skin's caches (find_candidates). They change no result, so a checkpoint need
  // not hold them: a model read from one rebuilds them at its first detection.
  verlet_skin<D> spring_skin_;
  candidate_cache spring_cache_;
  std::vector<facet<D>> cached_facets_;
  std::vector<contact_key> block_keys_;
  contact_history<state> block_history_;
  std::vector<semi_spring<D>> springs_;
  std::vector<vec<D>> spring_x_;
  std::vector<double> spring_r_;
  std::vector<std::pair<index, index>> facet_pairs_;
  std::vector<block_contact<D>> block_contacts_;
  std::vector<vec<D>> block_force_;  // per block–block contact, on the mother (this step)
  std::vector<spawned_particle<D>> spawned_;
  std::vector<std::pair<index, voigt>> pending_stress_;
  std::vector<std::pair<index, index>> bonded_bodies_;
};

}  // namespace bpcm
