#pragma once
/// \file
/// The coupled model (solve/model.hpp) decomposed among MPI ranks, with results identical bit
/// for bit to the same model on one rank, for any number of ranks (docs/mpi.md "The coupled
/// model").
///
/// The particles are decomposed as in distributed_dem (mpi/decomposed.hpp): every rank holds
/// its own particles and their ghosts in the order of their global ids and runs the one-rank
/// particle phase on them. The blocks are replicated: every rank holds every element, node and
/// block–block contact and computes them all, identically, so the nodes need no exchange of
/// their own. Where a rank's step depends on the particles of other ranks, the model's step
/// meets the other ranks (model::step_synced, with this file's rank_sync):
///   - the reactions of the particle–block contacts on the nodes: each rank records those of
///     its own particles' contacts instead of adding them (particle_phase::defer_node_terms),
///     and every rank adds all ranks' records in key order, the order of the one-rank sum,
///     after the particle forces and at every node substep of a multi-rate step;
///   - the stable step: the node rates of the particle–block springs the same way; the
///     particles' limits over the owned particles only (a ghost's are partial), reduced to the
///     smallest, and the work counts of the multi-rate choice summed;
///   - replacement: every rank replaces the same elements (they are replicated) with the same
///     random numbers, so every rank makes the same particles; they take the global ids after the
///     last, belong to the rank of their region and join the ghost updates of the ranks within
///     the ghost reach, all worked out alike on every rank (decomposed::adopt); the reach of the
///     replaced sides is measured while every rank holds them all, and Eq. 30 runs on every
///     rank's generated contacts together, gathered in key order, so the preloads and the
///     replacement records are one rank's;
///   - the ghosts are updated right after the integration, before a replacement or a
///     re-estimate of the step reads their positions.
/// The kinetic energy and the gathered model are formed in the one-rank order on rank 0.
///
/// Observers see the whole model, gathered on rank 0 on the steps where one of them is due
/// (solve/observer.hpp, step_with).
///
/// Not decomposed: the blocks' own work (every rank computes every element and block–block
/// contact), a scene built in parts, and the sums of an energy budget and of the frames, which
/// read the gathered model (docs/mpi.md).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/time_step.hpp"
#include "bpcm/couple/generated_contacts.hpp"
#include "bpcm/io/checkpoint.hpp"
#include "bpcm/mpi/communicator.hpp"
#include "bpcm/mpi/decomposed.hpp"
#include "bpcm/solve/model.hpp"
#include "bpcm/solve/observer.hpp"

namespace bpcm::mpi {

/// How mpi::decomposed reaches into a model<Config> (a friend of it).
template <class Config>
struct model_host {
  using system = model<Config>;
  static constexpr int dim = system::D;
  using state = typename system::state;
  using law = typename system::contact_law_type;
  /// What travels with a particle beyond the store: where it started, the element it came
  /// from, and its share of the multi-rate impulse windows.
  struct extra {
    vec<dim> x0;
    index origin;
    vec<dim> impulse, next_impulse;
    angular<dim> spin, next_spin;
    std::uint8_t generated;  ///< waits for its first contacts, with its element's stress
    voigt stress;
  };
  using generated = generated_contacts<dim, law>;

  static const periodic_box<dim>& box(const system& m) { return m.phase_.box; }
  /// The candidates' margin, and with replacement the widest reach of a replaced element's
  /// sides in the detection of its particles' first contacts (less than a diameter, Eq. 2).
  static double reach_margin(const system& m, double r_max) {
    return m.settings.contact_tolerance + m.settings.verlet_skin +
           (m.settings.replacement ? 2.0 * r_max : 0.0);
  }
  static bool needs_rebuild(const system& m) {
    return m.phase_.skin.needs_rebuild(m.particles.x, m.blocks.nodes.x);
  }
  static double time_step(const system& m) { return m.time_step(); }

  static extra extra_of(const system& m, index i) {
    const auto k = static_cast<std::size_t>(i);
    extra e{m.particle_x0[k],
            m.particle_origin[k],
            vec<dim>::Zero(),
            vec<dim>::Zero(),
            dimension<dim>::zero_angular(),
            dimension<dim>::zero_angular(),
            0,
            voigt::Zero()};
    if (const voigt* s = generated::stress_of(m.pending_stress_, i)) e.generated = 1, e.stress = *s;
    if (!m.window_.impulse.empty()) {
      e.impulse = m.window_.impulse[k];
      e.next_impulse = m.next_window_.impulse[k];
      e.spin = m.window_.spin[k];
      e.next_spin = m.next_window_.spin[k];
    }
    return e;
  }

  static void install(system& m, particle_store<dim> store, std::vector<extra> extras,
                      std::vector<index> ids, std::vector<std::uint8_t> ghost,
                      contact_history<state> history) {
    m.particles = std::move(store);
    m.particle_x0.clear();
    m.particle_origin.clear();
    m.pending_stress_.clear();
    for (std::size_t k = 0; k < extras.size(); ++k) {
      const extra& e = extras[k];
      m.particle_x0.push_back(e.x0);
      m.particle_origin.push_back(e.origin);
      if (e.generated) m.pending_stress_.push_back({static_cast<index>(k), e.stress});
    }
    // The windows exist after a multi-rate step only (the same steps on every rank).
    if (!m.window_.impulse.empty()) {
      m.window_.impulse.clear(), m.window_.spin.clear();
      m.next_window_.impulse.clear(), m.next_window_.spin.clear();
      for (const extra& e : extras) {
        m.window_.impulse.push_back(e.impulse), m.window_.spin.push_back(e.spin);
        m.next_window_.impulse.push_back(e.next_impulse),
            m.next_window_.spin.push_back(e.next_spin);
      }
    }
    // A rank's part records the node side of its particle–block contacts for the exchange; the
    // whole scene adds its own.
    m.phase_.defer_node_terms = !ids.empty();
    m.phase_.scene_ids = std::move(ids);
    m.phase_.ghost = std::move(ghost);
    m.phase_.restore(history);
    // The whole scene's particles passed Eq. 2's check before it was decomposed.
    m.tolerance_checked_for_ = m.particles.size();
  }

  /// After a replacement generated the particles from local number `first` on (the same on
  /// every rank, each rank holding them all): Eq. 2's check and the reach of the replaced sides
  /// on all of them; the replacement records take global ids; `ids` are the local particles'
  /// global ids, `ghost` this rank's ghost flags of the new ones.
  static void adopt(system& m, index first, std::size_t records, long long first_id,
                    const std::vector<index>& ids, const std::vector<std::uint8_t>& ghost) {
    m.check_contact_tolerance();
    m.measure_pending_reach();
    for (std::size_t k = records; k < m.replacements.size(); ++k)
      m.replacements[k].first_particle =
          static_cast<index>(first_id + (m.replacements[k].first_particle - first));
    for (index i = first; i < m.particles.size(); ++i)
      m.phase_.scene_ids.push_back(ids[static_cast<std::size_t>(i)]);
    m.phase_.ghost.insert(m.phase_.ghost.end(), ghost.begin(), ghost.end());
  }

  static void check(const system& m) {
    require(m.phase_.scene_ids.empty() && m.phase_.ghost.empty(),
            "distributed_model: the scene is already a rank's part");
  }
};

template <class Config>
class distributed_model : public decomposed<model_host<Config>> {
  using base = decomposed<model_host<Config>>;

 public:
  using system = model<Config>;
  static constexpr int D = system::D;
  using typename base::settings;

  /// Decomposes `whole`, the complete model, which every rank builds identically (blocks,
  /// particles, contact table, bonds, settings and time step). Eq. 2's check and, without a
  /// time step, the stable step are done on the whole model first, as one rank does them.
  distributed_model(communicator comm, system whole, settings s = {})
      : base(comm, prepared(std::move(whole)), s, "distributed_model") {}

  /// Decomposes the model of a checkpoint file (io/checkpoint.hpp), written by write_checkpoint
  /// on any number of ranks or by a one-rank model: rank 0 reads it and every rank restores
  /// it, with the same checks and, for a bad file, the same `bpcm:` error on every rank.
  distributed_model(communicator comm, const std::filesystem::path& path, settings s = {})
      : base(comm, prepared(read_whole(comm, path)), s, "distributed_model") {}

  // ---- the run ----

  void step() { step_with(this->local_.blocks.damping); }

  /// One step with another damping policy (model::step_with), then the observers: rank 0 asks
  /// its observers whether one of them reads the model after this step (observer_due,
  /// solve/observer.hpp) and, if one does, the whole model is gathered on rank 0 in the one-rank
  /// order and every observer there is called as obs(model). An energy budget or a monitor
  /// thus sees what it sees on one rank, bit for bit; an observer without `due` costs a gather
  /// of every particle per step, one sampled at intervals (observe/every.hpp) a gather per
  /// sample. Only rank 0's observers are read: the other ranks may pass the same ones or none
  /// (they must not write the same files), but every rank calls step_with together. The model
  /// the observers see is the same object from call to call (an observer may keep a reference
  /// to it until the next gathered step). An observer with node_substep(model) is also called
  /// after every node substep, on its rank with the rank's model, whose nodes are every rank's.
  template <damping_policy Damp, class... Observers>
  void step_with(const Damp& damp, Observers&... observers) {
    this->redistribute_if_due();
    rank_sync sync{this};
    this->local_.step_synced(damp, sync, observers...);
    observe(observers...);
  }

  /// Steps until `t_end` (model::run_until), with the observers of step_with.
  template <class... Observers>
  void run_until(double t_end, Observers&&... observers) {
    while (this->local_.time < t_end - 0.5 * this->local_.time_step())
      step_with(this->local_.blocks.damping, observers...);
  }

  /// model::settle: `duration` seconds with local damping α, then everything at rest.
  void settle(double duration, double alpha = 0.8) {
    require(duration >= 0.0, "settle duration must be >= 0, got ", duration);
    system& m = this->local_;
    const double t0 = m.time;
    const long long s0 = m.step_count;
    const local_damping damping(alpha);
    const auto steps = static_cast<long long>(std::ceil(duration / m.time_step()));
    for (long long s = 0; s < steps; ++s) step_with(damping);
    m.end_settling(t0, s0);
  }

  double time_step() const { return this->local_.time_step(); }
  long long step_count() const { return this->local_.step_count; }

  // ---- reductions in the one-rank order ----

  /// Kinetic energy of the particles and the block nodes, as model::kinetic_energy sums it
  /// (every rank gets it).
  double kinetic_energy() {
    double e = 0.0;
    const particle_store<D> whole = this->gather(0);
    if (this->comm_.rank() == 0) {
      e = whole.kinetic_energy();
      const auto& n = this->local_.blocks.nodes;
      for (index i = 0; i < n.size(); ++i) e += 0.5 * n.m[i] * n.v[i].squaredNorm();
    }
    this->comm_.broadcast(e, 0);
    return e;
  }

  /// The whole model on every rank (decomposed::gather_system): it continues on one rank, or
  /// decomposed again on any number of ranks, with the results of the uninterrupted run.
  system gather_model() { return this->gather_system(); }

  /// Writes the whole model's checkpoint (io/checkpoint.hpp) from rank 0, the file one rank
  /// would write. Collective; a failure to write stops every rank with rank 0's `bpcm:` error,
  /// and the previous file at `path` is kept.
  void write_checkpoint(const std::filesystem::path& path) {
    const std::optional<system> whole = this->gather_system_on(0, false);
    this->on_root([&] { bpcm::write_checkpoint(*whole, path); });
  }

 private:
  /// The observers' part of step_with: rank 0 decides for every rank whether to gather. An
  /// observer that does not read the whole model (needs_whole_model) is called with rank 0's
  /// part after every step.
  template <class... Observers>
  void observe(Observers&... observers) {
    const bool root = this->comm_.rank() == 0;
    std::uint8_t due = 0;
    if (root)
      due =
          ((needs_whole_model<Observers> && observer_due(observers, this->local_)) || ... || false)
              ? 1
              : 0;
    this->comm_.broadcast(due, 0);
    if (due) {
      if (root && !observed_) observed_.emplace();
      this->gather_system_into(0, false, root ? &*observed_ : nullptr);
    }
    if (!root) return;
    [[maybe_unused]] const auto call = [&](auto& o) {
      if constexpr (!needs_whole_model<std::remove_cvref_t<decltype(o)>>)
        o(std::as_const(this->local_));
      else if (due)
        o(*observed_);
    };
    (call(observers), ...);
  }

  /// The whole model the observers read on rank 0, one object for the run (observe).
  std::optional<system> observed_;

  /// Where the model's step meets the other ranks (see the file comment).
  struct rank_sync {
    distributed_model* d;

    void block_reactions(node_store<D>& nodes, const std::vector<block_reaction<D>>& mine) {
      d->add_block_reactions(nodes, mine);
    }

    /// The rates of every rank's particle–block springs on the nodes, added in key order.
    void node_springs(stable_step_bound& on_nodes, const std::vector<node_spring_rate>& mine) {
      std::vector<node_spring_rate> rates;
      d->gather_owned(mine, rates, [](const auto& x, const auto& y) {
        return x.key < y.key || (x.key == y.key && x.j < y.j);
      });
      for (const node_spring_rate& r : rates)
        on_nodes.add_rate(step_class::particle_block_contacts, static_cast<std::size_t>(r.node),
                          r.rate);
    }

    /// A ghost's bound is partial: only the owner's counts.
    void own_particles(stable_step_bound& on_particles) {
      for (index i = 0; i < d->local_.particles.size(); ++i)
        if (!d->owns(i)) on_particles.drop(static_cast<std::size_t>(i));
    }

    /// The smallest limit of each kind over the ranks (the entity of a particle as its global
    /// id; of two equal limits the lower id, as one rank's scan finds it first).
    void reduce(particle_step_limits& l) {
      const auto global = [this](step_limit& s) {
        if (s.kind == step_entity::particle && s.entity >= 0)
          s.entity = d->ids()[static_cast<std::size_t>(s.entity)];
      };
      global(l.combined);
      for (step_limit& s : l.of) global(s);
      byte_buffer out;
      out.put(l);
      byte_buffer all = d->comm_.all_gather(out);
      const auto better = [](const step_limit& x, const step_limit& y) {
        return x.critical < y.critical || (x.critical == y.critical && x.entity < y.entity);
      };
      bool first = true;
      while (!all.done()) {
        const auto r = all.get<particle_step_limits>();
        if (first) {
          l = r;
          first = false;
          continue;
        }
        if (better(r.combined, l.combined)) l.combined = r.combined, l.dominant = r.dominant;
        for (std::size_t c = 0; c < l.of.size(); ++c)
          if (better(r.of[c], l.of[c])) l.of[c] = r.of[c];
      }
    }

    long long sum(long long n) { return d->comm_.sum(n); }

    /// The ghosts' new positions and velocities, before replacement and a re-estimate of the
    /// step read them.
    void integrated(system&) { d->update_ghosts(); }

    /// The particles of this step's replacements (every rank made them all, from the same
    /// elements and the same random numbers).
    void particles_added(system& m, index first, std::size_t records) {
      const long long first_id = d->global_count();
      const std::vector<std::uint8_t> ghost = d->adopt(first);
      model_host<Config>::adopt(m, first, records, first_id, d->ids(), ghost);
    }

    /// Eq. 30 on every rank's generated contacts together: each contact from the owner of its
    /// first particle, with what its initialisation reads (state, parameters, kinematics, the
    /// origins and stresses of its particles), in key order on every rank; the states that
    /// come out are put back into the contacts this rank holds.
    template <class G, class Stresses, class Origin, class Params, class Kinematics, class Run>
    void initialise_generated(G& g, const Stresses& stresses, const Origin& origin,
                              Params&& params_of, Kinematics&& kinematics, Run&& run) {
      using contact = active_contact<D>;
      using state = typename system::state;
      using params = std::remove_cvref_t<decltype(params_of(std::declval<const contact&>()))>;
      using motion = std::remove_cvref_t<decltype(kinematics(std::declval<const contact&>()))>;
      struct entry {
        contact c;
        state st;
        params p;
        motion k;
        index origin_a, origin_b;
        std::uint8_t generated_a, generated_b;
        voigt stress_a, stress_b;
      };
      const std::vector<index>& ids = d->ids();
      const auto pair = [](const contact& c) {
        return c.key.kind == contact_kind::particle_particle;
      };
      byte_buffer out;
      for (std::size_t i = 0; i < g.contacts.size(); ++i) {
        const contact& c = g.contacts[i];
        if (!d->owns(c.key.a)) continue;
        entry e{c, *g.states[i],  params_of(c), kinematics(c), origin[c.key.a], no_index, 0,
                0, voigt::Zero(), voigt::Zero()};
        e.c.key.a = ids[static_cast<std::size_t>(c.key.a)];
        if (const voigt* s = G::stress_of(stresses, c.key.a)) e.generated_a = 1, e.stress_a = *s;
        if (pair(c)) {
          e.c.key.b = ids[static_cast<std::size_t>(c.key.b)];
          e.origin_b = origin[c.key.b];
          if (const voigt* s = G::stress_of(stresses, c.key.b)) e.generated_b = 1, e.stress_b = *s;
        }
        out.put(e);
      }
      byte_buffer all = d->comm_.all_gather(out);
      std::vector<entry> es;
      while (!all.done()) es.push_back(all.get<entry>());
      std::sort(es.begin(), es.end(),
                [](const entry& x, const entry& y) { return x.c.key < y.c.key; });
      // The particles met, numbered in the order of their global ids (which keeps the key order).
      std::vector<index> met;
      for (const entry& e : es) {
        met.push_back(e.c.key.a);
        if (pair(e.c)) met.push_back(e.c.key.b);
      }
      std::sort(met.begin(), met.end());
      met.erase(std::unique(met.begin(), met.end()), met.end());
      const auto number = [&met](index id) {
        return static_cast<index>(std::lower_bound(met.begin(), met.end(), id) - met.begin());
      };
      G whole;
      std::vector<state> states;
      std::vector<params> ps;
      std::vector<motion> ks;
      typename G::stress_list whole_stresses;
      std::vector<index> whole_origin(met.size(), no_index);
      for (const entry& e : es) {
        contact c = e.c;
        c.key.a = number(e.c.key.a);
        whole_origin[static_cast<std::size_t>(c.key.a)] = e.origin_a;
        if (e.generated_a) whole_stresses.push_back({c.key.a, e.stress_a});
        if (pair(c)) {
          c.key.b = number(e.c.key.b);
          whole_origin[static_cast<std::size_t>(c.key.b)] = e.origin_b;
          if (e.generated_b) whole_stresses.push_back({c.key.b, e.stress_b});
        }
        whole.contacts.push_back(c);
        states.push_back(e.st);
        ps.push_back(e.p);
        ks.push_back(e.k);
      }
      std::sort(whole_stresses.begin(), whole_stresses.end(),
                [](const auto& x, const auto& y) { return x.first < y.first; });
      whole_stresses.erase(
          std::unique(whole_stresses.begin(), whole_stresses.end(),
                      [](const auto& x, const auto& y) { return x.first == y.first; }),
          whole_stresses.end());
      for (state& st : states) whole.states.push_back(&st);
      const auto at = [&whole](const contact& c) {
        return static_cast<std::size_t>(&c - whole.contacts.data());
      };
      run(
          whole, whole_stresses, std::span<const index>(whole_origin),
          [&](const contact& c) -> const params& { return ps[at(c)]; },
          [&](const contact& c) { return ks[at(c)]; });
      for (std::size_t i = 0; i < g.contacts.size(); ++i) {
        contact_key key = g.contacts[i].key;
        key.a = ids[static_cast<std::size_t>(key.a)];
        if (key.kind == contact_kind::particle_particle)
          key.b = ids[static_cast<std::size_t>(key.b)];
        const auto it =
            std::lower_bound(es.begin(), es.end(), key,
                             [](const entry& e, const contact_key& k) { return e.c.key < k; });
        if (it != es.end() && it->c.key == key)
          *g.states[i] = states[static_cast<std::size_t>(it - es.begin())];
      }
    }
  };

  /// Eq. 2's check and the first stable step, on the whole model; and where generated particles
  /// wait for their first contacts (a replacement at a fixed step), the reach of their elements'
  /// sides, which a rank could not measure from its part (model::measure_pending_reach: one rank
  /// measures it at the next detection, from the same positions).
  static system prepared(system whole) {
    whole.check_contact_tolerance();
    if (whole.time_step() <= 0.0) whole.use_stable_time_step();
    if (whole.generated_waiting() && whole.pending_reach_.empty()) whole.measure_pending_reach();
    return whole;
  }

  static system read_whole(communicator comm, const std::filesystem::path& path) {
    system whole;
    restore_checkpoint(whole, base::file_from_root(comm, path), path.string());
    return whole;
  }
};

}  // namespace bpcm::mpi
