#pragma once
/// \file
/// A DEM system: particles against each other and against prescribed (fixed or moving) blocks.
/// It is the particle phase (solve/particle_phase.hpp: broad phase, Verlet candidates, pair and
/// particle–block contacts, the parameter table, bonds and the spring part of the stable step)
/// with the stores it acts on, the leap-frog integrator (solve/particle_integrator.hpp) and the
/// prescribed motion of the blocks, all resolved at compile time. One step:
///
///   1. (at every `sort_every`-th Verlet rebuild, sort the store spatially;) the phase's forces:
///      candidates rebuilt when the skin says so, gravity, pairs, particle–block contacts;
///   2. integrate particles (damping per DOF), move the prescribed block nodes.
///
/// Block nodes here are all prescribed (rigid boundaries moving at a given velocity); the
/// reaction forces the particles exert are accumulated in block_nodes.f for output.
///
/// Periodic boundaries (`box`, detect/periodic.hpp) act on particle pairs along any subset of
/// axes: a pair across a face carries the image offset of its second particle. Frozen particles
/// (freeze(), LAMMPS `fix freeze`) never move but keep their velocities, which enter the contact
/// dashpots; pairs of two frozen particles are not detected (LAMMPS `neigh_modify exclude`).
///
/// Results are bit-identical for any number of threads (solve/particle_phase.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bpcm/block/node_store.hpp"
#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/time_step.hpp"
#include "bpcm/detect/brute_force.hpp"
#include "bpcm/law/damping.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/particle_integrator.hpp"
#include "bpcm/solve/particle_phase.hpp"

namespace bpcm {

template <int D, class Law, damping_policy Damping = no_damping, class BroadPhase = brute_force>
requires contact_law<Law, D> && broad_phase<BroadPhase, D>
class dem_system : public particle_phase<D, Law, BroadPhase> {
  using phase = particle_phase<D, Law, BroadPhase>;
  // io/dem_checkpoint.hpp saves and restores every member that carries state, private ones
  // included: a member added here that survives a step must be added there as one line.
  friend struct dem_checkpoint_access;

 public:
  using typename phase::params;
  using typename phase::state;
  using damping_type = Damping;
  static constexpr int dim = D;
  static constexpr double default_safety = 0.2;

  particle_store<D> particles;
  node_store<D> block_nodes;
  vec<D> gravity = vec<D>::Zero();
  Damping damping;
  bool lock_rotation = false;
  /// Integrate the orientation (angle, quaternion) of the particles. Contacts of spheres do not
  /// depend on it; switch it off when nobody reads particles.q (saves the quaternion update).
  bool integrate_orientation = true;
  /// Spatial sorting of the particle store (solve/spatial_sort.hpp) at every `sort_every`-th
  /// Verlet rebuild, the first one included; 0: never. Sorting renumbers the particles:
  /// particle_ids() says which particle (by its index when added) sits in each slot.
  long sort_every = 0;
  double time = 0.0;

  explicit dem_system(Damping d = Damping{}, BroadPhase b = BroadPhase{}) : phase(b), damping(d) {}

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
    this->invalidate();
    return first;
  }

  /// Freezes particle i where it is (LAMMPS `fix freeze`): it never moves, its velocities are
  /// kept as given and enter the dashpots of its contacts; frozen pairs are not detected.
  void freeze(index i) {
    require(i >= 0 && i < particles.size(), "freeze: particle ", i, " does not exist (",
            particles.size(), " particles)");
    particles.fixed[i] = frozen_particle;
    this->invalidate();
  }

  /// Bonds particles a and b with the initial strengths of their contact parameters; the bond
  /// holds them together (tension up to T·A_eq, Eq. 19) until it breaks, even across a gap.
  void bond(index a, index b) {
    static_assert(
        contact_law_traits<Law, D>::bondable,
        "bpcm: dem_system::bond needs a contact law that can bond (bonded_state<D>(p) and "
        "intact<D>(s), contact_law_traits::bondable)");
    phase::bond(particles, a, b);
  }

  /// Bonds particle p to block cell `cell` (particle_phase::bond_to_block): it holds across a gap,
  /// on the cell's closest free facet, until Eq. 19 or Eq. 20 breaks it.
  void bond_to_block(index p, index cell) {
    static_assert(
        contact_law_traits<Law, D>::bondable,
        "bpcm: dem_system::bond_to_block needs a contact law that can bond (bonded_state<D>(p) and "
        "intact<D>(s), contact_law_traits::bondable)");
    require(cell >= 0 && cell < static_cast<index>(cells_.size()), "bond_to_block: block cell ",
            cell, " does not exist (", cells_.size(), " cells)");
    phase::bond_to_block(particles, p, cell, cell_material_[static_cast<std::size_t>(cell)]);
  }

  /// The spring limit 2/√(max λ) of the current contacts and of those that may form
  /// (particle_phase::add_springs).
  double critical_time_step() {
    stable_step_bound bound(static_cast<std::size_t>(particles.size()));
    this->add_springs(scene(), lock_rotation, bound);
    return bound.critical();
  }

  /// `safety` × critical_time_step(): the step use_stable_time_step() takes.
  double stable_time_step(double safety = default_safety) {
    require(safety > 0.0 && safety <= 1.0, "time step safety factor must be in (0, 1], got ",
            safety);
    const double crit = critical_time_step();
    require(std::isfinite(crit),
            "no stable time step: no contact parameters for any particle (call set_contact)");
    return safety * crit;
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

  /// Sets the time step to stable_time_step(safety).
  void use_stable_time_step(double safety = default_safety) { dt_ = stable_time_step(safety); }

  double time_step() const { return dt_; }

  void step() { step_with(damping); }

  /// One step with another damping policy (e.g. local damping while settling).
  template <damping_policy Damp>
  void step_with(const Damp& damp) {
    if (dt_ <= 0.0) use_stable_time_step();
    if (sort_every > 0 && this->skin.needs_rebuild(particles.x, block_nodes.x) &&
        this->rebuilds() % sort_every == 0)
      sort_particles();
    block_nodes.clear_forces();
    // The variable-step central difference, as in model::step_with: the contact increments take
    // the step of the motion just made, the kick the mean of the old and the new step.
    this->forces(scene(), gravity, last_step_ > 0.0 ? last_step_ : dt_, damp);
    leapfrog_particles<D>(particles, dt_, damp, {lock_rotation, integrate_orientation},
                          0.5 * (last_step_ + dt_) / dt_);
    last_step_ = dt_;
    for (index n = 0; n < block_nodes.size(); ++n) block_nodes.x[n] += dt_ * block_nodes.v[n];
    time += dt_;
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
    last_step_ = 0.0;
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

  const std::vector<facet<D>>& facets() const { return facets_; }
  /// Number of spatial sorts so far.
  long sorts() const { return sorts_; }

  /// ids[i]: the index particle i had when it was added (the store order before any sort).
  std::vector<index> particle_ids() const {
    std::vector<index> ids = ids_;
    for (auto i = static_cast<index>(ids.size()); i < particles.size(); ++i) ids.push_back(i);
    return ids;
  }

  /// What the phase acts on: the stores, the facets and the cell materials.
  particle_scene<D> scene() { return {particles, block_nodes, facets_, cell_material_}; }

 private:
  /// Puts the store in Morton order (particle_phase::sort_particles) and keeps the ids.
  void sort_particles() {
    if (particles.size() < 2) return;
    const std::vector<index> ids = particle_ids();
    const std::vector<index> order = phase::sort_particles(particles);
    ids_.resize(order.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      ids_[i] = ids[static_cast<std::size_t>(order[i])];
    ++sorts_;
  }

  double dt_ = 0.0;
  double last_step_ = 0.0;  // Δt of the last step; 0 from rest (the next kick is a half one)
  long sorts_ = 0;
  std::vector<index> ids_;  // see particle_ids()
  std::vector<std::array<index, D + 1>> cells_;
  std::vector<int> cell_material_;
  std::vector<facet<D>> facets_;
};

}  // namespace bpcm
