#pragma once
/// \file
/// A DEM system (solve/dem_system.hpp) decomposed among MPI ranks, with results identical bit
/// for bit to the same system on one rank, for any number of ranks (docs/mpi.md).
///
/// Every rank holds a `dem_system` of its own particles and their ghosts: copies of the
/// particles within one interaction reach plus the Verlet skin of its region (2 r_max +
/// tolerance + skin), found through the periodic images too. The rank's system runs the one-rank
/// engine unchanged on that store. Its forces on the owned particles are complete and equal to
/// the one-rank ones to the last bit:
///   - the store is kept in the order of the particles' global ids (their indices in the whole
///     scene), and the thread chunks follow the global ids (particle_phase::scene_ids), so every
///     force sum runs over the same contacts in the same order as on one rank;
///   - a pair's force and state are functions of the two particles alone, so a pair across two
///     ranks is computed on both, identically (the "full" ghost scheme, no force is sent back);
///     pairs of two ghosts are not computed (particle_phase::ghost);
///   - the Verlet rebuilds happen at the same steps as on one rank (any rank's skin trigger
///     rebuilds all), which keeps the periodic wrap of the positions, done at rebuilds, in step.
///
/// One step: the rebuild test (one reduction); at a rebuild, the redistribution (below); the
/// rank's step (forces, leap-frog of its store, ghosts included, whose values are then
/// overwritten); the ghost update: every owner sends the new positions and velocities of its
/// particles to the ranks that hold them as ghosts (messages to neighbours only).
///
/// The decomposition itself (regions, ghosts, redistribution, ghost update) is mpi/decomposed.hpp,
/// which distributed_model shares; this file is its host for a dem_system.
///
/// Redistribution at a rebuild: the regions are recursive coordinate bisection (mpi/rcb.hpp),
/// weighted by 1 + the number of contacts of each particle, computed again when the heaviest
/// rank carries more than `rebalance_threshold` × the mean weight. Every particle goes to its
/// owner and to every rank within the ghost reach, with its contact states: the state of a pair
/// travels with its lower-id particle from that particle's owner, which always holds both
/// (a particle in contact is within the reach), and a particle–block state with its particle.
/// A bond whose partner is beyond the ghost reach of a rank that needs it is an error.
///
/// Blocks (prescribed, rigid) are on every rank, and their motion is computed on every rank.
/// The reactions of the particles on them, `local().block_nodes.f`, are those of one rank on
/// every rank, bit for bit: each rank records the reaction of every contact of its own
/// particles as it adds it (particle_phase::record_block_reactions), all ranks receive all
/// records, and each adds them up again from zero in key order, the order of one rank's sum.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/io/dem_checkpoint.hpp"
#include "bpcm/mpi/communicator.hpp"
#include "bpcm/mpi/decomposed.hpp"
#include "bpcm/solve/dem_system.hpp"

namespace bpcm::mpi {

/// How mpi::decomposed reaches into a dem_system.
template <int D, class Law, damping_policy Damping, class BroadPhase>
struct dem_host {
  using system = dem_system<D, Law, Damping, BroadPhase>;
  static constexpr int dim = D;
  using state = typename system::state;
  using law = Law;
  using extra = no_extra;

  static const periodic_box<D>& box(const system& s) { return s.box; }
  static double reach_margin(const system& s, double) { return s.skin.margin(s.contact_tolerance); }
  static bool needs_rebuild(const system& s) {
    return s.skin.needs_rebuild(s.particles.x, s.block_nodes.x);
  }
  static extra extra_of(const system&, index) { return {}; }
  static double time_step(const system& s) { return s.time_step(); }
  static void install(system& s, particle_store<D> store, std::vector<extra>,
                      std::vector<index> ids, std::vector<std::uint8_t> ghost,
                      contact_history<state> history) {
    s.particles = std::move(store);
    // A rank's part records its reactions for the exchange; the whole scene adds its own.
    s.record_block_reactions = !ids.empty();
    s.scene_ids = std::move(ids);
    s.ghost = std::move(ghost);
    s.restore(history);
  }
  static void check(const system& s) {
    require(s.sort_every == 0, "distributed_dem needs sort_every = 0 (got ", s.sort_every,
            "): the store is kept in the order of the global ids; sort the scene before");
    require(s.scene_ids.empty() && s.ghost.empty(),
            "distributed_dem: the scene is already a rank's part");
  }
};

template <int D, class Law, damping_policy Damping = no_damping, class BroadPhase = brute_force>
class distributed_dem : public decomposed<dem_host<D, Law, Damping, BroadPhase>> {
  using base = decomposed<dem_host<D, Law, Damping, BroadPhase>>;

 public:
  using system = dem_system<D, Law, Damping, BroadPhase>;
  using state = typename system::state;
  using typename base::settings;

  /// Decomposes `whole`, the complete scene, which every rank builds identically (particles,
  /// blocks, contact table, bonds, time step and settings). A scene that has run keeps its
  /// contact states and its clock; one without a time step takes its stable step.
  distributed_dem(communicator comm, system whole, settings s = {})
      : base(comm, with_step(std::move(whole)), s, "distributed_dem") {}

  /// Decomposes a scene built in parts, so that no rank holds the whole of it: `part` has this
  /// rank's share of the particles, whose global ids are `ids` (ascending; the ranks' parts
  /// together hold every id of 0 … N − 1 once), and the whole scene's blocks, contact table,
  /// settings and clock, the same on every rank. Bonds and contact states between particles of
  /// one part are kept; a bond between two parts is not expressible (build its particles in one
  /// part). A time step left unset (on every rank) becomes the stable step of the whole scene.
  distributed_dem(communicator comm, system part, std::vector<index> ids, settings s = {})
      : base(comm, std::move(part), std::move(ids), s, "distributed_dem") {
    if (this->local_.time_step() <= 0.0)
      this->local_.set_time_step(system::default_safety * critical_time_step(), true);
  }

  /// Decomposes the scene of a checkpoint file (io/dem_checkpoint.hpp), written by
  /// write_checkpoint on any number of ranks or by a one-rank system: rank 0 reads it and every
  /// rank restores it, with the same checks and, for a bad file, the same `bpcm:` error on
  /// every rank.
  distributed_dem(communicator comm, const std::filesystem::path& path, settings s = {},
                  BroadPhase broad = BroadPhase{})
      : base(comm, read_whole(comm, path, broad), s, "distributed_dem") {}

  // ---- the run ----

  void step() {
    this->redistribute_if_due();
    system& sys = this->local_;
    sys.step();
    // The reactions on the blocks: every rank's, from zero, in the one-rank order.
    if (sys.block_nodes.size() > 0) {
      sys.block_nodes.clear_forces();
      this->add_block_reactions(sys.block_nodes, sys.block_reactions());
    }
    this->update_ghosts();
  }

  /// Steps until `t_end` (the last step ends within half a step of it), as dem_system does.
  void run_until(double t_end) {
    while (this->local_.time < t_end - 0.5 * this->local_.time_step()) step();
  }

  double time_step() const { return this->local_.time_step(); }

  /// The smallest spring limit of all ranks: every particle's own estimate is complete on its
  /// owner, and a ghost's partial one is never below it.
  double critical_time_step() { return this->comm_.min(this->local_.critical_time_step()); }

  void set_time_step(double dt, bool force = false) {
    if (!force) {
      const double crit = critical_time_step();
      require(dt <= crit, "time step ", dt, " s exceeds the stable estimate ", crit,
              " s of the particle contacts");
    }
    this->local_.set_time_step(dt, true);
  }

  /// Kinetic energy of all particles, summed in the one-rank order (every rank gets it).
  double kinetic_energy() {
    double e = 0.0;
    particle_store<D> whole = this->gather(0);
    if (this->comm_.rank() == 0) e = whole.kinetic_energy();
    this->comm_.broadcast(e, 0);
    return e;
  }

  /// Writes the whole scene's checkpoint (io/dem_checkpoint.hpp) from rank 0, the file one rank
  /// would write: `distributed_dem(comm, path)` reads it on any number of ranks, and
  /// read_checkpoint reads it into a one-rank system. Collective; a failure to write stops
  /// every rank with rank 0's `bpcm:` error, and the previous file at `path` is kept.
  void write_checkpoint(const std::filesystem::path& path) {
    const std::optional<system> whole = this->gather_system_on(0, false);
    this->on_root([&] { bpcm::write_checkpoint(*whole, path); });
  }

 private:
  static system with_step(system whole) {
    if (whole.time_step() <= 0.0) whole.use_stable_time_step();
    return whole;
  }

  static system read_whole(communicator comm, const std::filesystem::path& path, BroadPhase broad) {
    system whole(Damping{}, broad);
    restore_checkpoint(whole, base::file_from_root(comm, path), path.string());
    return whole;
  }
};

}  // namespace bpcm::mpi
