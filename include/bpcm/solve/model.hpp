#pragma once
/// \file
/// `bpcm::model<Config>`: blocks and particles together, composed at compile time from one
/// policy per role (docs/architecture.md). The configuration names the dimension, the element, the
/// block law, the contact law and the generation strategy; the broad phase (default `pocm`), the
/// damping (default `no_damping`) and the replacement criterion (default `strength_exhausted`)
/// are optional (docs/customisation.md lists every role and its optional traits):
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
///  4. replace: every element that the replacement criterion (`Config::criterion`, default
///     `strength_exhausted`: cohesion or tensile strength at zero) declares failed is deleted and
///     the generation policy puts particles in its place (couple/replacement.hpp); their first
///     contacts inherit the element's strength and its stress (Eq. 30).
/// With settings.node_substeps ≠ 1 the block nodes take several substeps of steps 2–3 per step
/// of the particles (multi_rate_step, docs/conventions.md "Multi-rate stepping").
/// Every loop runs in a fixed order, so a run is bit-identical when repeated with the same seed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/block/block_system.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/config.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/core/time_step.hpp"
#include "bpcm/couple/block_contacts.hpp"
#include "bpcm/couple/generated_contacts.hpp"
#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/couple/replacement.hpp"
#include "bpcm/couple/replacement_criterion.hpp"
#include "bpcm/couple/semi_spring.hpp"
#include "bpcm/couple/unloaded_start.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/particle_block.hpp"
#include "bpcm/detect/particle_pair.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/detect/verlet.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/damping.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/particle_phase.hpp"

namespace bpcm {

namespace detail {
/// An optional role of the configuration: `Member<C>` (an alias naming C's member type) where C
/// declares it, `Default` otherwise.
template <class Default, template <class> class Member, class C>
struct optional_role {
  using type = Default;
};
template <class Default, template <class> class Member, class C>
requires requires {
  typename Member<C>;
}
struct optional_role<Default, Member, C> {
  using type = Member<C>;
};
template <class C>
using broad_phase_member = typename C::broad_phase;
template <class C>
using criterion_member = typename C::criterion;
template <class C>
using damping_member = typename C::damping;
}  // namespace detail

/// The strength that the bonded first contacts of a replaced element's particles start with
/// (docs/coupling.md §1, "What is inherited").
enum class inherited_strength : std::uint8_t {
  /// T0 and C0 of the contact table for the pair's materials: the strength of the block's
  /// material, which the paper's contacts inherit (§3.3); the default.
  contact_table,
  /// The failed element's own tensile strength and cohesion when it was replaced (the smaller of
  /// two elements' for a contact between their particles): one of them is zero, so the mode the
  /// element failed in starts broken.
  failed_element,
};

/// Run-time settings of a model (the policies are compile-time).
struct model_settings {
  double contact_tolerance = 0.0;    ///< paper Eq. 2
  double element_safety = 0.5;       ///< fraction of the element stable step (docs/theory.md §2.3)
  double contact_safety = 0.2;       ///< fraction of the contact spring limit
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
  inherited_strength bond_strength = inherited_strength::contact_table;  ///< of those bonds
  int retime_interval = 100;  ///< steps between re-estimates of the stable step
  /// Multi-rate stepping (docs/conventions.md "Multi-rate stepping"): the block nodes (element
  /// forces, gravity, block–block contacts) take this many substeps per step of the particles,
  /// the particle–block forces on the nodes held over the step. 1: one rate for everything
  /// (the default). 0: chosen at every estimate of the step from the two rates' limits, where
  /// the estimated work per simulated second falls (time_step_report::substeps).
  int node_substeps = 1;
};

/// The most block-node substeps per particle step that node_substeps = 0 chooses.
inline constexpr int max_node_substeps = 64;

/// What one replacement did (for monitors and tests).
struct replacement_record {
  double time;
  index element;
  index first_particle;
  index particle_count;
  /// Spring energy F²/2k that the Eq. 30 preload put into the first contacts of its particles
  /// (a contact between two elements replaced together counts half for each); set when the
  /// contacts are found, at the next step's detection (observe/energy_budget.hpp books it).
  double preload_energy = 0.0;
  /// The element's strain energy V ½ σ:C⁻¹:σ when replaced: the most its preload may store.
  double strain_energy = 0.0;
  /// K_c − K_l ≤ 0: the part of the element's lumped kinetic energy that its true mass
  /// distribution does not have (couple/replacement.hpp); booked as `replacement_lumping`.
  double kinetic_lumping = 0.0;
};

/// The particles' share of the stable step (model::step_report): their combined limit, the
/// limit of each class, and the class with the largest share at the combined limit's particle.
struct particle_step_limits {
  step_limit combined;
  std::array<step_limit, step_class_count> of;
  step_class dominant = step_class::particle_contacts;
};

/// Where a step of a model meets the other ranks of a decomposed model
/// (mpi/distributed_model.hpp: the node side of the particle–block contacts, the particles'
/// limits of the stable step, the work counts of the multi-rate choice). A model on its own
/// meets nobody: every call is empty, and the step is the one-rank step.
struct one_rank {
  template <int D>
  void block_reactions(node_store<D>&, const std::vector<block_reaction<D>>&) {}
  void node_springs(stable_step_bound&, const std::vector<node_spring_rate>&) {}
  void own_particles(stable_step_bound&) {}
  void reduce(particle_step_limits&) {}
  long long sum(long long n) { return n; }
  /// After the integration, before replacement and any estimate of the step that reads the
  /// particles' new positions.
  template <class M>
  void integrated(M&) {}
  template <class M>
  void particles_added(M&, index, std::size_t) {}
  /// Eq. 30 on the generated contacts this rank found: `run(g, stresses, origin, params_of,
  /// kinematics)` initialises them.
  template <class G, class Stresses, class Origin, class Params, class Kinematics, class Run>
  void initialise_generated(G& g, const Stresses& stresses, const Origin& origin,
                            Params&& params_of, Kinematics&& kinematics, Run&& run) {
    run(g, stresses, std::span<const index>(origin), params_of, kinematics);
  }
};

namespace mpi {
template <class Config>
struct model_host;
template <class Config>
class distributed_model;
}  // namespace mpi

template <class Config>
class model {
  static_assert(check_config<Config>());
  // io/checkpoint.hpp saves and restores every member that carries state, private ones included:
  // a member added here that survives a step must be added as one line to
  // checkpoint_access::model_fields there (and checkpoint_version bumped).
  friend struct checkpoint_access;
  // The decomposed model steps a rank's part through step_synced (mpi/distributed_model.hpp).
  template <class>
  friend struct mpi::model_host;
  template <class>
  friend class mpi::distributed_model;

 public:
  static constexpr int D = Config::dim;
  using element_type = typename Config::element;
  using block_law_type = typename Config::block_law;
  using contact_law_type = typename Config::contact_law;
  using generation_type = typename Config::generation;
  using broad_phase_type =
      typename detail::optional_role<pocm, detail::broad_phase_member, Config>::type;
  using damping_type =
      typename detail::optional_role<no_damping, detail::damping_member, Config>::type;
  using criterion_type =
      typename detail::optional_role<strength_exhausted, detail::criterion_member, Config>::type;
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
  void bond(index a, index b) {
    static_assert(contact_law_traits<contact_law_type, D>::bondable,
                  "bpcm: model::bond needs a contact law that can bond (bonded_state<D>(p) and "
                  "intact<D>(s), contact_law_traits::bondable)");
    phase_.bond(particles, a, b);
  }

  /// Bonds particle p to block element `element` with the strengths of their contact parameters:
  /// the bond holds across a gap, on the element's closest free facet, until Eq. 19 or Eq. 20
  /// breaks it or the element is replaced (particle_phase::bond_to_block).
  void bond_to_block(index p, index element) {
    static_assert(
        contact_law_traits<contact_law_type, D>::bondable,
        "bpcm: model::bond_to_block needs a contact law that can bond (bonded_state<D>(p) and "
        "intact<D>(s), contact_law_traits::bondable)");
    const index ne = blocks.elements.size();
    require(p >= 0 && p < particles.size(), "bond_to_block: particle ", p, " does not exist (",
            particles.size(), " particles)");
    require(element >= 0 && element < ne && blocks.elements.alive[element],
            "bond_to_block: element ", element, " is not a live element (", ne, " elements)");
    phase_.bond_to_block(particles, p, element,
                         body_material_[static_cast<std::size_t>(blocks.elements.body[element])]);
  }

  /// Bonds the interface between bodies a and b (a cemented joint): the block–block contacts
  /// between them that the next detection finds start bonded with the tension and cohesion of
  /// their contact parameters (Eqs. 19–21 on each semi-spring's area). Contacts that form later,
  /// and those of a bond that broke, are frictional: the bond is brittle.
  void bond_bodies(index a, index b) {
    static_assert(
        contact_law_traits<contact_law_type, D>::bondable,
        "bpcm: model::bond_bodies needs a contact law that can bond (bonded_state<D>(p) and "
        "intact<D>(s), contact_law_traits::bondable)");
    const index n = static_cast<index>(blocks.bodies.size());
    require(a >= 0 && b >= 0 && a < n && b < n && a != b, "bond_bodies: bad body pair (", a, ", ",
            b, ") for ", n, " bodies");
    semi_springs_.bond_bodies(a, b);
  }

  void set_gravity(const vec<D>& g) {
    require(g.allFinite(), "gravity must be finite, got (", g.transpose(), ")");
    gravity_ = g;
    blocks.gravity = g;
  }
  const vec<D>& gravity() const { return gravity_; }

  // ---- time step ----

  /// The stable step: element_safety × the element stable step, and contact_safety × the
  /// spring limit of every contact (particles and block nodes, docs/theory.md §2.3).
  double stable_time_step() {
    const time_step_report r = step_report();
    require(std::isfinite(r.time_step) && r.time_step > 0.0,
            "no stable time step: the model has no live element and no particle with contact "
            "parameters (add blocks or call set_contact)");
    return r.time_step;
  }

  /// Which entity sets the stable step, with the limit of every class (core/time_step.hpp,
  /// docs/conventions.md "Time step"): the live elements' stable step, and the Gershgorin
  /// bound of each class of springs on the particles and block nodes, each contact with its
  /// own pair's stiffness and masses.
  time_step_report step_report() {
    one_rank alone;
    return step_report_with(alone);
  }

  /// The block-node substeps per particle step for the rates of report r: the fixed
  /// settings.node_substeps, or (0) the n = ⌈particle rate / block rate⌉ when it makes the
  /// estimated work per simulated second, (particle work + n × block work) / Δt, smaller than at
  /// one rate. The work of a step is counted as one unit per particle (with its pair contacts)
  /// and one per unit of what a substep repeats: a live element, a block–block contact, and a
  /// particle–block contact on a moving node (`substepped`; docs/conventions.md "Multi-rate
  /// stepping").
  int substeps_for(const time_step_report& r, double by_elements, double by_springs,
                   double particle_work, double substepped) const {
    const int n = settings.node_substeps;
    require(n >= 0 && n <= max_node_substeps, "model: node_substeps must be in [0, ",
            max_node_substeps, "], got ", n);
    if (n != 0) return n;
    if (!(r.block_rate_step > 0.0) || !std::isfinite(r.particle_rate_step) ||
        !(r.particle_rate_step > r.block_rate_step))
      return 1;
    const double ratio = r.particle_rate_step / r.block_rate_step;
    const int split = static_cast<int>(std::min<double>(std::ceil(ratio), max_node_substeps));
    const double block_work =
        static_cast<double>(std::count(blocks.elements.alive.begin(), blocks.elements.alive.end(),
                                       std::uint8_t{1})) +
        static_cast<double>(semi_springs_.contacts().size()) + substepped;
    const double single = std::min(by_elements, by_springs);
    const double multi = std::min(r.particle_rate_step, split * r.block_rate_step);
    const double cost_single = (particle_work + block_work) / single;
    const double cost_multi = (particle_work + split * block_work) / multi;
    return cost_multi < cost_single ? split : 1;
  }

 private:
  /// step_report with the particles of all ranks (`sync`, see one_rank).
  template <class Sync>
  time_step_report step_report_with(Sync& sync) {
    detect_with(sync);
    time_step_report r;
    r.element_safety = settings.element_safety;
    r.contact_safety = settings.contact_safety;
    if (blocks.elements.size() > 0) r.elements = blocks.critical_element();
    stable_step_bound on_particles(static_cast<std::size_t>(particles.size()),
                                   step_entity::particle);
    stable_step_bound on_nodes(static_cast<std::size_t>(blocks.nodes.size()), step_entity::node);
    phase_.detect(scene());
    phase_.add_springs(scene(), settings.lock_rotation, on_particles, &on_nodes);
    sync.node_springs(on_nodes, phase_.node_spring_rates());
    sync.own_particles(on_particles);
    semi_springs_.add_springs(block_scene_of(), phase_.table(), on_nodes);
    const auto no_body = [](std::size_t) { return index{-1}; };
    const auto node_body = [this](std::size_t n) { return body_of_node(static_cast<index>(n)); };
    particle_step_limits pl;
    pl.combined = on_particles.combined(no_body);
    for (int c = 1; c < step_class_count; ++c)
      pl.of[static_cast<std::size_t>(c)] = on_particles.of(static_cast<step_class>(c), no_body);
    if (pl.combined.bounded())
      pl.dominant = on_particles.dominant(static_cast<std::size_t>(pl.combined.entity));
    sync.reduce(pl);
    r.springs = pl.combined;
    r.springs.take_min(on_nodes.combined(node_body));
    r.classes[0] = r.elements;
    for (int c = 1; c < step_class_count; ++c) {
      const auto k = static_cast<step_class>(c);
      r.classes[static_cast<std::size_t>(c)] = pl.of[static_cast<std::size_t>(c)];
      r.classes[static_cast<std::size_t>(c)].take_min(on_nodes.of(k, node_body));
    }
    const double by_elements = settings.element_safety * r.elements.critical;
    const double by_springs = settings.contact_safety * r.springs.critical;
    // The two rates of a multi-rate step: the block nodes' own forces (elements, block–block
    // springs), and the particles with every spring that touches one (on the nodes too: the
    // particle–block forces act at the particles' rate).
    step_limit particle_rate = pl.combined;
    particle_rate.take_min(on_nodes.of(step_class::particle_block_contacts, node_body));
    r.block_rate_step =
        std::min(by_elements, settings.contact_safety *
                                  on_nodes.of(step_class::block_springs, node_body).critical);
    r.particle_rate_step = settings.contact_safety * particle_rate.critical;
    const auto ghosts = static_cast<long long>(
        std::count(phase_.ghost.begin(), phase_.ghost.end(), std::uint8_t{1}));
    r.substeps = substeps_for(
        r, by_elements, by_springs,
        static_cast<double>(sync.sum(static_cast<long long>(particles.size()) - ghosts)),
        static_cast<double>(
            sync.sum(static_cast<long long>(phase_.substepped_block_contacts(blocks.nodes)))));
    if (r.substeps > 1) {
      // The particles' step, at most `substeps` block steps; the nodes take Δt / n.
      r.time_step = std::min(r.particle_rate_step, r.substeps * r.block_rate_step);
      r.node_step = r.time_step / r.substeps;
      if (r.time_step == r.particle_rate_step) {
        r.governing_entity = particle_rate;
        r.governing = particle_rate.kind == step_entity::particle
                          ? pl.dominant
                          : step_class::particle_block_contacts;
      } else if (r.block_rate_step == by_elements) {
        r.governing = step_class::block_elements;
        r.governing_entity = r.elements;
      } else {
        r.governing = step_class::block_springs;
        r.governing_entity = on_nodes.of(step_class::block_springs, node_body);
      }
      return r;
    }
    if (by_elements <= by_springs) {
      r.time_step = by_elements;
      r.governing = step_class::block_elements;
      r.governing_entity = r.elements;
    } else {
      r.time_step = by_springs;
      r.governing_entity = r.springs;
      r.governing = r.springs.kind == step_entity::particle
                        ? pl.dominant
                        : on_nodes.dominant(static_cast<std::size_t>(r.springs.entity));
    }
    r.node_step = r.time_step;
    return r;
  }

 public:
  /// The report of the last estimate of the stable step (use_stable_time_step(), every
  /// retime_interval steps, after a replacement, and when a block–block contact formed).
  const time_step_report& last_step_report() const { return report_; }
  /// How many times the stable step has been estimated (a change of last_step_report()).
  long long step_estimates() const { return estimates_; }

  /// Uses stable_time_step(), re-estimated every `retime_interval` steps and after each
  /// replacement.
  void use_stable_time_step() {
    auto_step_ = true;
    estimate_time_step();
  }

  /// A user time step; one above the stable estimate is rejected unless `force`.
  void set_time_step(double dt, bool force = false) {
    require(std::isfinite(dt) && dt > 0.0, "time step must be positive, got ", dt);
    if (!force) {
      const double crit = critical_time_step();
      require(
          dt <= crit, "time step ", dt, " s exceeds the stable limit ", crit,
          " s (element stable step and contact springs, docs/theory.md §2.3); use a smaller step "
          "or force it");
    }
    auto_step_ = false;
    dt_ = dt;
  }
  double time_step() const { return dt_; }

  /// The stability limit itself: the element stable step and the contact spring limit, without
  /// the safety factors.
  double critical_time_step() {
    const time_step_report r = step_report();
    return std::min(r.elements.critical, r.springs.critical);
  }

  // ---- stepping ----

  void step() { step_with(blocks.damping); }

  /// One step with another damping policy for nodes and particles (e.g. local damping while a
  /// scene settles under gravity). An observer with a member `node_substep(model)` is called after
  /// every block-node substep of a multi-rate step (observe/energy_budget.hpp books the nodes'
  /// work there); run_until passes its observers.
  template <damping_policy Damp, class... Observers>
  void step_with(const Damp& damp, Observers&... observers) {
    one_rank alone;
    step_synced(damp, alone, observers...);
  }

 private:
  /// step_with with the particles of all ranks (`sync`, see one_rank).
  template <damping_policy Damp, class Sync, class... Observers>
  void step_synced(const Damp& damp, Sync& sync, Observers&... observers) {
    if (dt_ <= 0.0) use_stable_time_step();
    if (auto_step_ && settings.retime_interval > 0 && step_count > 0 &&
        step_count % settings.retime_interval == 0)
      estimate_time_step_with(sync);
    if (!auto_step_) substeps_ = std::max(settings.node_substeps, 1);
    detect_with(sync);
    if (substeps_ > 1) {
      multi_rate_step(damp, sync, observers...);
      return;
    }
    // 2. forces. The variable-step central difference: the increments of the motion that
    // brought x^n (element strains, contact springs) are v^{n−½} times the step that made it,
    // Δt_old; the first step takes Δt, as if the initial velocities had acted over one step.
    const double motion = last_step_ > 0.0 ? last_step_ : dt_;
    blocks.clear_forces();
    blocks.add_internal_forces(motion);
    blocks.add_gravity();
    // The particle phase sets every particle's force to its weight and adds all particle
    // contacts, with the replacement screen on the fresh ones (start_unloaded).
    phase_.forces(scene(), gravity_, motion, damp, replacement_screen{this});
    sync.block_reactions(blocks.nodes, phase_.block_reactions());
    if (!window_.impulse.empty()) {
      // Back from a multi-rate step: its last window's defect is given back (the nodes' share of
      // the next window is already counted in this step's evaluation, a one-off O(Δt³) offset).
      give_back_impulse_defect(0.5 * (last_step_ + dt_));
      window_ = {};
      next_window_ = {};
    }
    semi_springs_.forces(block_scene_of(), phase_.table(), motion, damp);
    // 3. integrate: v^{n+½} = v^{n−½} + ½(Δt_old + Δt) a^n, x^{n+1} = x^n + Δt v^{n+½}; from rest
    // Δt_old = 0, a half kick, so s = at²/2 exactly.
    const double kick = 0.5 * (last_step_ + dt_) / dt_;
    leapfrog_nodes(blocks.nodes, damp, dt_, kick);
    leapfrog_particles<D>(particles, dt_, damp, settings.lock_rotation, kick);
    last_step_ = dt_;
    last_node_step_ = dt_;
    last_substeps_ = 1;
    sync.integrated(*this);
    finish_step(sync);
  }

 public:
  /// Block-node substeps of the step in use (1: a single rate) and the length of the last one.
  int node_substeps() const { return substeps_; }
  /// The block-node substeps that the last step took.
  int last_step_substeps() const { return last_substeps_; }
  double node_step() const { return last_node_step_ > 0.0 ? last_node_step_ : dt_; }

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
    end_settling(t0, s0);
  }

 private:
  /// The end of settle(): the clock back at t0 and s0, every free velocity zero.
  void end_settling(double t0, long long s0) {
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
    last_step_ = 0.0;
    last_node_step_ = 0.0;
  }

 public:
  /// Steps until `t_end`; after every step each observer is called as `obs(*this)`.
  template <class... Observers>
  void run_until(double t_end, Observers&&... observers) {
    if (dt_ <= 0.0) use_stable_time_step();
    while (time < t_end - 0.5 * dt_) {
      step_with(blocks.damping, observers...);
      (observers(*this), ...);
    }
  }

  // ---- replacement ----

  /// Deletes every live element that the replacement criterion declares failed (by default
  /// `strength_exhausted`: its cohesion or tensile strength has reached zero) and generates its
  /// particles; returns how many elements were replaced.
  index replace_failed_elements() {
    index count = 0;
    for (index e = 0; e < blocks.elements.size(); ++e) {
      if (!blocks.elements.alive[e]) continue;
      if (!failed(e)) continue;
      replace(e);
      ++count;
    }
    return count;
  }

  /// Whether the replacement criterion declares live element e failed.
  bool failed(index e) const {
    const element_condition<block_law_type> c{e, blocks.material_of(e).law,
                                              blocks.elements.state[e], blocks.elements.stress[e],
                                              blocks.elements.volume0[e]};
    return static_cast<bool>(criterion_type::failed(c));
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
    // The strain energy as the energy budget measures it (at x^{n+½}); without elastic moduli
    // the law states none, and the preload is not bounded.
    double strain_energy = std::numeric_limits<double>::infinity();
    if constexpr (block_law_traits<block_law_type>::elastic_moduli)
      strain_energy =
          midstep_strain_energy<element_type>(blocks.coordinates(e), snap.v, snap.stress,
                                              elastic_moduli_of<block_law_type>(material.law), dt_);
    replacements.push_back({time, e, first, static_cast<index>(spawned_.size()), 0.0, strain_energy,
                            snap.consistent_kinetic_energy() - snap.lumped_kinetic_energy()});
    topology_changed_ = true;
    replaced_waiting_ = replaced_waiting_ || !spawned_.empty();
  }

  // ---- observation ----

  /// Particle contacts of the last step (pairs and particle–block, in key order), their forces
  /// and states (the history also holds bonds waiting for the next rebuild): the particle
  /// phase's views, as dem_system has them.
  using particle_contact = active_contact<D>;
  const std::vector<particle_contact>& contacts() const { return phase_.contacts(); }
  const std::vector<contact_force<D>>& contact_forces() const { return phase_.contact_forces(); }
  const contact_history<state>& history() const { return phase_.history(); }
  /// fn(key, state) for every particle–particle entry of history(), in its order.
  template <class Fn>
  void visit_pair_history(Fn&& fn) const {
    phase_.visit_pair_history(std::forward<Fn>(fn));
  }
  /// fn(key, state) for every entry of history(), in its order, without collecting it.
  template <class Fn>
  void visit_history(Fn&& fn) const {
    phase_.visit_history(std::forward<Fn>(fn));
  }
  /// Block–block contacts (semi-springs and semi-edges) of the last detection.
  const std::vector<block_contact<D>>& block_contacts() const { return semi_springs_.contacts(); }
  /// The force of each block contact of the last step on its mother facet (the son takes the
  /// opposite), aligned with block_contacts() while no detection has run since.
  const std::vector<vec<D>>& block_contact_forces() const { return semi_springs_.contact_forces(); }
  /// The state of each block contact (aligned with block_contacts()).
  const state& block_contact_state(std::size_t i) const {
    return semi_springs_.history.state(static_cast<index>(i));
  }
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
  /// The particle phase the model steps its particles with (solve/particle_phase.hpp), for
  /// diagnostics and benchmarks: its parameter table, candidates and thread chunks.
  const particle_phase<D, contact_law_type, broad_phase_type>& phase() const { return phase_; }
  /// The contact material of a body (add_block's `contact_material`).
  int body_contact_material(index body) const {
    return body_material_.at(static_cast<std::size_t>(body));
  }
  long long spring_broad_phase_runs() const { return semi_springs_.broad_phase_runs(); }
  index live_elements() const {
    index n = 0;
    for (auto a : blocks.elements.alive) n += a ? 1 : 0;
    return n;
  }

 private:
  // ---- detection ----

  void refresh_topology() {
    // Facets a replacement freed: those new since the last refresh (ids cell·(D+1) + local side).
    std::vector<index> before;
    if (generated_waiting())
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
    if (generated_waiting())
      for (std::size_t f = 0; f < facets_.size(); ++f)
        freed_[f] = std::binary_search(before.begin(), before.end(), facet_id(f)) ? 0 : 1;
    semi_springs_.indent = settings.semi_spring_indent;
    semi_springs_.make_springs(blocks.nodes.x, facets_);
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

  /// A stable id of facet f: (cell, local facet).
  index facet_id(std::size_t f) const {
    return facets_[f].cell * (D + 1) + static_cast<index>(facet_local_[f]);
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

  /// What the block–block contacts act on.
  block_scene<D> block_scene_of() {
    return {blocks.nodes, facets_, facet_local_, blocks.elements.nodes, cell_body_, body_material_};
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
    if (settings.bond_strength == inherited_strength::failed_element) {
      require(contact_law_traits<contact_law_type, D>::takes_element_strength,
              "model: bond_strength = failed_element needs a contact law with "
              "bonded_state(params, tensile, cohesion)");
    }
    semi_springs_.contact_tolerance = settings.contact_tolerance;
    semi_springs_.indent = settings.semi_spring_indent;
    semi_springs_.penalty = settings.block_penalty;
    semi_springs_.skin_width = settings.verlet_skin;
  }

  /// Detection before the forces: the facets after replacements, the Eq. 30 initialisation of
  /// the first contacts of generated particles, and the block–block contacts. The particle
  /// contacts themselves are found by the particle phase inside its force pass.
  void detect() {
    one_rank alone;
    detect_with(alone);
  }
  template <class Sync>
  void detect_with(Sync& sync) {
    if (topology_changed_ || particles.size() != tolerance_checked_for_ ||
        settings.contact_tolerance != phase_.contact_tolerance)
      check_contact_tolerance();
    if (topology_changed_) {
      refresh_topology();
      phase_.invalidate();
    }
    configure_phase();
    // After a replacement: the contacts now, screened (freed facets are screened here only),
    // and the first contacts of the generated particles initialised.
    if (generated_waiting() || !freed_.empty()) {
      // The first contacts of generated particles are found out to their sides' reach
      // (couple/generated_contacts.hpp): the single inscribed particle touches one side only.
      if (generated_waiting() && pending_reach_.empty()) measure_pending_reach();
      phase_.contact_tolerance = generated_contacts<D, contact_law_type>::widest(
          pending_reach_, settings.contact_tolerance);
      phase_.detect(scene(), replacement_screen{this});
      phase_.contact_tolerance = settings.contact_tolerance;
      if (generated_waiting()) initialise_generated_contacts(sync);
    }
    freed_.clear();
    semi_springs_.detect(block_scene_of(), phase_.table());
    check_formed_block_contacts();
  }

  /// The screen of the particle phase's force pass: a fresh contact of a generated particle,
  /// or of a facet freed by the last replacements, found deeper than stale_overlap × its size
  /// starts unloaded (see start_unloaded).
  struct replacement_screen {
    static constexpr bool active = contact_law_traits<contact_law_type, D>::starts_unloaded;
    const model* m;
    void pair(index a, index b, double overlap, state& st) const {
      if constexpr (active) {
        if (st.started) return;
        if (m->particle_origin[a] == no_index && m->particle_origin[b] == no_index) return;
        if (overlap > stale_overlap * std::min(m->particles.r[a], m->particles.r[b]))
          start_unloaded<contact_law_type, D>(st);
      }
    }
    void block(index p, index facet, double overlap, state& st) const {
      if constexpr (active) {
        if (st.started) return;
        if (m->particle_origin[p] == no_index && !m->freed_facet(facet)) return;
        if (overlap > stale_overlap * m->particles.r[p]) start_unloaded<contact_law_type, D>(st);
      }
    }
    /// Whether facet f is a side that particle p, generated by a replacement still to be
    /// initialised, must reach (Eq. 30): the narrow phase keeps its vertex or edge hits there
    /// even where a nearer side holds that feature (detect/particle_block.hpp).
    bool own_side(index p, index f) const {
      return m->freed_facet(f) &&
             generated_contacts<D, contact_law_type>::generated(m->pending_stress_, p);
    }
  };

  /// Whether particles generated by a replacement wait for their first contacts (on every rank
  /// of a decomposed model alike, whether or not this rank holds some of them).
  bool generated_waiting() const { return replaced_waiting_ || !pending_stress_.empty(); }

  /// How far the sides of each element replaced since the last detection reach
  /// (generated_contacts::reach_of_sides), from all of the element's generated particles.
  void measure_pending_reach() {
    std::sort(pending_stress_.begin(), pending_stress_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    pending_reach_ = generated_contacts<D, contact_law_type>::reach_of_sides(
        pending_stress_, particle_origin, particles.x, particles.r,
        [this](index e) { return snapshot_of(e); });
  }

  /// The first contacts of the particles generated by the last replacements, found at the
  /// current positions, bonded and preloaded by Eq. 30 (couple/generated_contacts.hpp); the
  /// contacts of every rank together (`sync`) in a decomposed model.
  template <class Sync>
  void initialise_generated_contacts(Sync& sync) {
    generated_contacts<D, contact_law_type> g;
    phase_.visit_contacts(scene(), [&](const particle_contact& c, state& st) {
      const bool pair = c.key.kind == contact_kind::particle_particle;
      if (!g.generated(pending_stress_, c.key.a) &&
          !(pair && g.generated(pending_stress_, c.key.b)))
        return;
      g.contacts.push_back(c);
      g.states.push_back(&st);
    });
    const auto run = [this](auto& gc, const auto& stresses, std::span<const index> origin,
                            auto&& params_of, auto&& kinematics) {
      gc.initialise(
          stresses, origin, pending_reach_, settings.contact_tolerance, bonding(),
          [this](index e) { return snapshot_of(e); },
          [this](index e, const particle_contact& c) { return shared_side(e, c); }, params_of,
          kinematics, [this](index e) { return record_of(e).strain_energy; },
          [this](index e) {
            return std::pair{blocks.tensile_strength(e), blocks.cohesion(e)};
          },
          [this](index e, double energy) { record_of(e).preload_energy += energy; });
    };
    sync.initialise_generated(
        g, pending_stress_, particle_origin,
        [this](const particle_contact& c) -> const params& { return phase_.params_of(scene(), c); },
        [this](const particle_contact& c) { return phase_.kinematics(scene(), c, 0.0); }, run);
    pending_stress_.clear();
    pending_reach_.clear();
    replaced_waiting_ = false;
  }

  /// Eq. 2: tol < min(d_min, L_min), the smallest particle diameter and the smallest altitude of
  /// a live element, so that no contact is found across a particle or an element. Checked when
  /// the tolerance, the particles or the elements change, generated particles included (before
  /// their first contacts are found).
  void check_contact_tolerance() {
    const double tol = settings.contact_tolerance;
    require(std::isfinite(tol) && tol >= 0.0, "model: contact_tolerance must be >= 0, got ", tol);
    tolerance_checked_for_ = particles.size();
    if (tol == 0.0) return;
    for (index i = 0; i < particles.size(); ++i)
      require(tol < 2.0 * particles.r[i], "model: contact_tolerance ", tol,
              " m is not below the diameter ", 2.0 * particles.r[i], " m of particle ", i,
              particle_origin[i] != no_index ? " (generated in element " : "",
              particle_origin[i] != no_index ? std::to_string(particle_origin[i]) + ")" : "",
              "; Eq. 2 needs tol < min(d_min, L_min)");
    for (index e = 0; e < blocks.elements.size(); ++e) {
      if (!blocks.elements.alive[e]) continue;
      const double h =
          smallest_altitude<element_type>(element_type::shape_gradients(blocks.coordinates(e)));
      require(tol < h, "model: contact_tolerance ", tol, " m is not below the smallest altitude ",
              h, " m of element ", e, "; Eq. 2 needs tol < min(d_min, L_min)");
    }
  }

  /// The side of element e (the local node opposite it) that the block facet of particle–block
  /// contact c is, or −1: the facet of the neighbour across that side has the side's nodes.
  int shared_side(index e, const particle_contact& c) const {
    if (c.key.kind != contact_kind::particle_block || c.facet == no_index) return -1;
    const auto& facet_nodes = facets_[static_cast<std::size_t>(c.facet)].nodes;
    const auto& conn = blocks.elements.nodes[e];
    for (int k = 0; k <= D; ++k) {
      bool all = true;
      for (int j = 0; j <= D && all; ++j)
        if (j != k)
          all = std::find(facet_nodes.begin(), facet_nodes.end(), conn[j]) != facet_nodes.end();
      if (all) return k;
    }
    return -1;
  }

  /// How the first contacts of generated particles are bonded (model_settings).
  first_contact_bonds bonding() const {
    if (!settings.bond_new_contacts) return first_contact_bonds::none;
    return settings.bond_strength == inherited_strength::failed_element
               ? first_contact_bonds::failed_element
               : first_contact_bonds::contact_table;
  }

  /// The replacement record of element e (the latest ones are searched first: the contacts are
  /// preloaded at the detection after the replacement).
  replacement_record& record_of(index e) {
    for (std::size_t k = replacements.size(); k-- > 0;)
      if (replacements[k].element == e) return replacements[k];
    fail("model: element ", e, " has no replacement record");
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

  // ---- stepping ----

  /// After the integration: the clock, and 4. replace.
  template <class Sync>
  void finish_step(Sync& sync) {
    time += dt_;
    blocks.time = time;
    ++step_count;
    if (!settings.replacement) return;
    const index first = particles.size();
    const std::size_t records = replacements.size();
    if (replace_failed_elements() == 0) return;
    sync.particles_added(*this, first, records);
    if (auto_step_) estimate_time_step_with(sync);
  }

  /// A multi-rate step (docs/conventions.md "Multi-rate stepping"), the subcycling of mixed
  /// explicit integration (Belytschko, Yen & Mullen 1979): every force at x^n; the particles
  /// advance by Δt; then the block nodes advance by n substeps h = Δt/n, each with its element
  /// forces, gravity, block–block contacts, and the particle–block contacts advanced over h with
  /// the particles moving at their new v^{n+½} (their positions interpolated linearly between x^n
  /// and x^{n+1}). The stiff side thus sees a boundary that moves smoothly, not the impulses of
  /// the soft one at the outer rate, which would ring its fast modes in resonance. The particles
  /// feel the contact forces at the steps' instants, the nodes at every substep: the difference
  /// of the two impulses of a step (a sum against an integral of one force history) is given to
  /// the particles in their next kick, so that momentum is exchanged exactly, one step late.
  template <damping_policy Damp, class Sync, class... Observers>
  void multi_rate_step(const Damp& damp, Sync& sync, Observers&... observers) {
    auto& nodes = blocks.nodes;
    const double motion = last_step_ > 0.0 ? last_step_ : dt_;
    const double h = dt_ / substeps_;
    blocks.clear_forces();
    // The particle–block springs were advanced to the last substep's start by that step's
    // substeps: this evaluation adds the increment of the last substep only.
    phase_.forces_at_rates(scene(), gravity_, motion, last_node_step_ > 0.0 ? last_node_step_ : h,
                           damp, replacement_screen{this});
    sync.block_reactions(nodes, phase_.block_reactions());
    // The particles' kick interval [t_n − ½Δt_old, t_n + ½Δt], the window of their impulse; the
    // first substep's forces (those just evaluated) act on the nodes over ½(h_old + h) inside it.
    const double interval = 0.5 * (last_step_ + dt_);
    const double window_end = 0.5 * dt_;
    give_back_impulse_defect(interval);
    phase_.add_block_impulses(particles, 0.5 * (last_node_step_ + h) - interval, window_.impulse,
                              window_.spin);
    leapfrog_particles<D>(particles, dt_, damp, settings.lock_rotation, interval / dt_);
    last_step_ = dt_;
    for (int k = 0; k < substeps_; ++k) {
      if (k > 0) {
        blocks.clear_forces();
        phase_.block_substep(scene(), h, damp);
        sync.block_reactions(nodes, phase_.block_reactions());
        // Substep k kicks the nodes over [(k − ½)h, (k + ½)h] after t_n: the part before the
        // window's end belongs to this step's window, the rest to the next one's.
        const double inside = std::clamp(window_end - (k - 0.5) * h, 0.0, h);
        if (inside > 0.0)
          phase_.add_block_impulses(particles, inside, window_.impulse, window_.spin);
        if (h - inside > 0.0)
          phase_.add_block_impulses(particles, h - inside, next_window_.impulse, next_window_.spin);
        semi_springs_.detect(block_scene_of(), phase_.table());
        // A contact formed inside the step: the block rate is estimated again before the next.
        if (semi_springs_.formed() > 0) retime_pending_ = true;
      }
      blocks.time = time + k * h;
      const double node_motion = last_node_step_ > 0.0 ? last_node_step_ : h;
      blocks.add_internal_forces(node_motion);
      blocks.add_gravity();
      semi_springs_.forces(block_scene_of(), phase_.table(), node_motion, damp);
      leapfrog_nodes(nodes, damp, h, 0.5 * (last_node_step_ + h) / h);
      last_node_step_ = h;
      (call_node_substep(observers), ...);
    }
    last_substeps_ = substeps_;
    sync.integrated(*this);
    finish_step(sync);
    if (retime_pending_ && auto_step_) estimate_time_step_with(sync);
    retime_pending_ = false;
  }

  /// The impulses of a multi-rate step's window, per particle (see impulse_window).
  struct impulse_window {
    std::vector<vec<D>> impulse;
    std::vector<angular<D>> spin;
    void resize(std::size_t n) {
      impulse.resize(n, vec<D>::Zero());
      spin.resize(n, dimension<D>::zero_angular());
    }
    void clear() {
      std::fill(impulse.begin(), impulse.end(), vec<D>::Zero());
      std::fill(spin.begin(), spin.end(), dimension<D>::zero_angular());
    }
  };

  /// Momentum of the particle–block contacts in a multi-rate step. The particles take F(t_n)
  /// over their window [t_n − ½Δt_old, t_n + ½Δt]; the nodes take the substeps' forces, which
  /// differ by the block's fast motion. The nodes' impulses falling in the window, minus the
  /// particles' own, are complete once the substeps pass the window's end: they are added to the
  /// particles' forces in the next kick (over `interval`), so the two sides exchange the same
  /// momentum. A window's defect is a quadrature error of the force history, third order in Δt
  /// for a smooth force, so giving it one step late keeps the method's second order.
  void give_back_impulse_defect(double interval) {
    const auto n = static_cast<std::size_t>(particles.size());
    window_.resize(n);
    next_window_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (particles.fixed[static_cast<index>(i)]) continue;
      particles.f[static_cast<index>(i)] += window_.impulse[i] / interval;
      particles.torque[static_cast<index>(i)] += window_.spin[i] / interval;
    }
    std::swap(window_, next_window_);
    next_window_.clear();
  }

  template <class Observer>
  void call_node_substep(Observer& o) {
    if constexpr (requires { o.node_substep(*this); }) o.node_substep(*this);
  }

  // ---- forces ----

  /// The stable step, re-estimated, with its report kept.
  void estimate_time_step() {
    one_rank alone;
    estimate_time_step_with(alone);
  }
  template <class Sync>
  void estimate_time_step_with(Sync& sync) {
    report_ = step_report_with(sync);
    require(std::isfinite(report_.time_step) && report_.time_step > 0.0,
            "no stable time step: the model has no live element and no particle with contact "
            "parameters (add blocks or call set_contact)");
    dt_ = report_.time_step;
    substeps_ = report_.substeps;
    ++estimates_;
  }

  /// A block–block contact that formed since the last estimate may hold its nodes at a shorter
  /// step than the one in use (a block that was in flight lands): the nodes' bound of the
  /// block–block springs is made again, and the step is shortened to contact_safety × its limit
  /// before the contact's first force. A pass over the semi-springs only: the particle–block
  /// springs on the nodes wait for the next full estimate (a restart, which has no memory of the
  /// last one, then takes the same steps).
  void check_formed_block_contacts() {
    if (!auto_step_ || dt_ <= 0.0 || semi_springs_.formed() == 0) return;
    stable_step_bound on_nodes(static_cast<std::size_t>(blocks.nodes.size()), step_entity::node);
    semi_springs_.add_springs(block_scene_of(), phase_.table(), on_nodes);
    const step_limit limit =
        on_nodes.combined([this](std::size_t i) { return body_of_node(static_cast<index>(i)); });
    // A step up to 5 % over the bound is kept: still 0.21 of the limit at the default safety,
    // and a contact that moves the bound by a little does not change the step (a block sliding
    // over a finely meshed bed meets a new son facet every few hundred steps).
    // In a multi-rate step the nodes' substep is what the springs bound.
    const double dt = settings.contact_safety * limit.critical;
    if (!(dt_ / substeps_ > 1.05 * dt)) return;
    dt_ = dt * substeps_;
    report_.time_step = dt_;
    report_.node_step = dt;
    report_.block_rate_step = std::min(report_.block_rate_step, dt);
    report_.springs.take_min(limit);
    report_.governing = on_nodes.dominant(static_cast<std::size_t>(limit.entity));
    report_.governing_entity = limit;
    report_.classes[static_cast<std::size_t>(report_.governing)].take_min(limit);
    ++estimates_;
  }

  /// The body whose node range holds node n.
  index body_of_node(index n) const {
    for (std::size_t b = 0; b < blocks.bodies.size(); ++b) {
      const auto& body = blocks.bodies[b];
      if (n >= body.first_node && n < body.first_node + body.node_count)
        return static_cast<index>(b);
    }
    return -1;
  }

  vec<D> gravity_ = vec<D>::Zero();
  double dt_ = 0.0;
  /// Δt of the step that brought the current positions; 0 from rest (the first step then kicks
  /// v^{½} = v^0 + ½Δt a^0).
  double last_step_ = 0.0;
  bool auto_step_ = true;
  /// Multi-rate stepping: the block-node substeps per step (of the step in use, of the last step
  /// taken) and the last substep's length (Δt at one rate; 0 from rest).
  int substeps_ = 1;
  int last_substeps_ = 1;
  double last_node_step_ = 0.0;
  bool retime_pending_ = false;  // a block–block contact formed inside a multi-rate step
  /// Per particle: the nodes' impulses of its particle–block contacts beyond its own, of the
  /// window of the last multi-rate step (to give back) and of the next one
  /// (give_back_impulse_defect).
  impulse_window window_, next_window_;
  time_step_report report_;
  long long estimates_ = 0;
  bool topology_changed_ = true;
  index tolerance_checked_for_ = -1;  // particle count at the last Eq. 2 check
  particle_phase<D, contact_law_type, broad_phase_type> phase_;
  std::vector<int> cell_material_;  // contact material of every cell (the particle phase's)
  std::vector<int> body_material_;
  std::vector<int> cell_body_;
  std::vector<int> live_incidence_;
  std::vector<facet<D>> facets_;
  std::vector<int> facet_local_;
  std::vector<char> freed_;  // per facet: freed by the last replacements (refresh_topology)
  block_contact_set<D, contact_law_type, broad_phase_type> semi_springs_;
  std::vector<spawned_particle<D>> spawned_;
  std::vector<std::pair<index, voigt>> pending_stress_;
  /// The reach of the replaced elements' sides, measured at the first detection after the
  /// replacement (or by a decomposed model when it generates them, measure_pending_reach).
  std::vector<typename generated_contacts<D, contact_law_type>::side_reach> pending_reach_;
  bool replaced_waiting_ = false;  // a replacement generated particles since the last detection
};

}  // namespace bpcm
