#pragma once
/// \file
/// A DEM system: particles against each other and against prescribed (fixed or moving) blocks.
/// It is a composition of the pieces a later `model<Config>` reuses — a broad phase and the
/// narrow phase (detect/), the contact history (solve/contact_history.hpp), a contact law
/// (law/), the force distribution on block nodes (couple/particle_block_force.hpp), a damping
/// policy and the leap-frog integrator (solve/particle_integrator.hpp) — all resolved at compile
/// time. One step:
///
///   1. detect at x^n: broad-phase candidates (rebuilt when the Verlet skin says so), particle
///      pairs and particle–block contacts (one per particle and block cell), plus every intact
///      bond; merge the contact history;
///   2. forces: gravity, then per contact the kinematics at the contact point with the
///      half-step velocities v^{n−½}, ω^{n−½} (Eq. 15), the law, and the force on both bodies;
///   3. integrate particles (damping per DOF), move the prescribed block nodes.
///
/// Block nodes here are all prescribed (rigid boundaries moving at a given velocity); the
/// reaction forces the particles exert are accumulated in block_nodes.f for output.
///
/// Periodic boundaries (`box`, detect/periodic.hpp) act on particle pairs along any subset of
/// axes: a pair across a face carries the image offset of its second particle. Frozen particles
/// (freeze(), LAMMPS `fix freeze`) never move but keep their velocities, which enter the contact
/// dashpots; pairs of two frozen particles are not detected (LAMMPS `neigh_modify exclude`).
///
/// Threads: per-contact forces are written into one slot per contact, then every particle
/// gathers its contacts in ascending contact order, so forces (and the whole run) are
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
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/particle/particle_store.hpp"
#include "bpcm/solve/contact_history.hpp"
#include "bpcm/solve/damping.hpp"
#include "bpcm/solve/parallel.hpp"
#include "bpcm/solve/particle_integrator.hpp"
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
  double contact_tolerance = 0.0;  ///< paper Eq. 2
  /// Broad-phase candidates are reused until something moved more than half this skin
  /// (detect/verlet.hpp); 0 rebuilds them whenever anything moved.
  verlet_skin<D> skin{0.0};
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
  void set_contact(int a, int b, const params& p) {
    require(a >= 0 && b >= 0, "contact material ids must be >= 0, got ", a, " and ", b);
    const int n = std::max({a, b, materials_ - 1}) + 1;
    if (n > materials_) {
      std::vector<params> table(static_cast<std::size_t>(n * n));
      std::vector<char> set(static_cast<std::size_t>(n * n), 0);
      for (int i = 0; i < materials_; ++i)
        for (int j = 0; j < materials_; ++j) {
          table[i * n + j] = table_[i * materials_ + j];
          set[i * n + j] = set_[i * materials_ + j];
        }
      table_.swap(table);
      set_.swap(set);
      materials_ = n;
    }
    table_[a * n + b] = table_[b * n + a] = p;
    set_[a * n + b] = set_[b * n + a] = 1;
  }

  const params& contact_params(int a, int b) const {
    require(a < materials_ && b < materials_ && set_[a * materials_ + b],
            "no contact parameters between materials ", a, " and ", b, " (call set_contact first)");
    return table_[a * materials_ + b];
  }

  /// Bonds particles a and b with the initial strengths of their contact parameters; the bond
  /// holds them together (tension up to T·A_eq, Eq. 19) until it breaks, even across a gap.
  void bond(index a, index b) requires bonding_contact_law<Law, D> {
    require(a >= 0 && b >= 0 && a < particles.size() && b < particles.size() && a != b,
            "bond: bad particle pair (", a, ", ", b, ") for ", particles.size(), " particles");
    if (a > b) std::swap(a, b);
    const params& p = contact_params(particles.material[a], particles.material[b]);
    history_.insert({a, b, contact_kind::particle_particle}, Law::template bonded_state<D>(p));
    detected_ = false;
  }

  /// Stable step 2/√(max λ) from the current contacts and, for every particle, one contact with
  /// a block and one with an equal particle that may form (solve/time_step.hpp). Normal and
  /// tangential springs are summed, which is conservative by up to √(1 + (1 + m r²/I) k_t/k_n)
  /// for a single contact.
  double critical_time_step() {
    if (!detected_) detect();
    const double lever = lock_rotation ? 0.0 : 1.0 / dimension<D>::inertia_factor;
    stable_step_bound bound(static_cast<std::size_t>(particles.size()));
    const double inf = std::numeric_limits<double>::infinity();
    for (const auto& c : contacts_) {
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
    std::vector<char> block_material(static_cast<std::size_t>(materials_), 0),
        particle_material(static_cast<std::size_t>(materials_), 0);
    for (int m : cell_material_)
      if (m < materials_) block_material[m] = 1;
    for (int m : particles.material)
      if (m < materials_) particle_material[m] = 1;
    for (index i = 0; i < particles.size(); ++i) {
      const int mi = particles.material[i];
      if (particles.fixed[i] || mi >= materials_) continue;
      for (int other = 0; other < materials_; ++other) {
        if (!set_[mi * materials_ + other]) continue;
        const params& p = table_[mi * materials_ + other];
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
              " s of the particle contacts (THEORY.md §2.3); use a smaller step or force it");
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
    detect();
    block_nodes.clear_forces();
    const auto nc = static_cast<std::ptrdiff_t>(contacts_.size());
    forces_.resize(contacts_.size());
    torque_.resize(2 * contacts_.size());
    // 1. Every contact on its own: kinematics, law, the torques on both particles.
    BPCM_PARALLEL_FOR(nc)
    for (std::ptrdiff_t i = 0; i < nc; ++i) {
      const active_contact<D>& c = contacts_[static_cast<std::size_t>(i)];
      const params& p = params_of(c);
      contact_kinematics<D> k = kinematics(c, dt_);
      if constexpr (contact_damping_policy<Damp>)
        k.normal_dashpot =
            damp.normal_dashpot(Law::template stiffness<D>(p, k).normal, k.reduced_mass, dt_);
      const contact_force<D> f =
          Law::template force<D>(p, history_.state(static_cast<index>(i)), k);
      forces_[static_cast<std::size_t>(i)] = f;
      // Slot 2i: the particle that takes +F (pair: b, at its image; particle–block: the
      // particle); slot 2i + 1: particle a of a pair, which takes −F.
      if (c.key.kind == contact_kind::particle_block) {
        torque_[2 * i] = dimension<D>::torque(c.point - particles.x[c.key.a], f.force);
      } else {
        torque_[2 * i] = dimension<D>::torque(c.point - (particles.x[c.key.b] + c.shift), f.force);
        torque_[2 * i + 1] =
            dimension<D>::torque(c.point - particles.x[c.key.a], (-f.force).eval());
      }
    }
    // 2. Every particle gathers gravity and its contacts in ascending contact order.
    const index np = particles.size();
    BPCM_PARALLEL_FOR(np)
    for (index q = 0; q < np; ++q) {
      vec<D> f = particles.fixed[q] ? vec<D>::Zero() : (particles.m[q] * gravity).eval();
      angular<D> t = dimension<D>::zero_angular();
      for (index e = by_particle_offset_[q]; e < by_particle_offset_[q + 1]; ++e) {
        const index slot = by_particle_[static_cast<std::size_t>(e)];
        const contact_force<D>& cf = forces_[static_cast<std::size_t>(slot >> 1)];
        if (slot & 1) {
          f += -cf.force;
        } else {
          f += cf.force;
        }
        t += torque_[static_cast<std::size_t>(slot)];
      }
      particles.f[q] = f;
      particles.torque[q] = t;
    }
    // 3. Reactions on the block nodes, in contact order (serial: nodes are shared).
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const active_contact<D>& c = contacts_[i];
      if (c.key.kind != contact_kind::particle_block) continue;
      for (int j = 0; j < c.node_count; ++j)
        block_nodes.f[c.nodes[j]] -= c.weights[j] * forces_[i].force;
    }
    leapfrog_particles<D>(particles, dt_, damp, lock_rotation, kick_);
    kick_ = 1.0;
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
    kick_ = 0.5;
  }

  /// Lets the particles settle into their contacts before the clock starts: `duration` seconds
  /// of steps with local damping α (THEORY.md §2.2), then restart_from_rest(). The contact forces
  /// built up (normal load, shear springs) are kept; `time` is not advanced. This is how a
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

  /// Contacts of the last step, in key order, with their forces and states.
  const std::vector<active_contact<D>>& contacts() const { return contacts_; }
  const std::vector<contact_force<D>>& contact_forces() const { return forces_; }
  const contact_history<state>& history() const { return history_; }
  const std::vector<facet<D>>& facets() const { return facets_; }

 private:
  const params& params_of(const active_contact<D>& c) const {
    if (c.key.kind == contact_kind::particle_block)
      return contact_params(particles.material[c.key.a], cell_material_[c.key.b]);
    return contact_params(particles.material[c.key.a], particles.material[c.key.b]);
  }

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
      const double ma = particles.m[a], mb = particles.m[b];
      if (particles.fixed[a] && !particles.fixed[b]) {
        k.reduced_mass = mb;
      } else if (particles.fixed[b] && !particles.fixed[a]) {
        k.reduced_mass = ma;
      } else {
        k.reduced_mass = ma * mb / (ma + mb);
      }
    }
    return k;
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

  void detect() {
    if (skin.needs_rebuild(particles.x, block_nodes.x)) find_candidates();
    contacts_.clear();
    for (const auto& pc : pair_candidates_) {
      const vec<D> xb = particles.x[pc.b] + pc.shift;
      if (auto hit = particle_particle<D>(particles.x[pc.a], particles.r[pc.a], xb,
                                          particles.r[pc.b], contact_tolerance)) {
        active_contact<D> c{
            {pc.a, pc.b, contact_kind::particle_particle}, hit->normal, hit->point, -hit->gap};
        c.shift = pc.shift;
        contacts_.push_back(c);
      }
    }
    const std::size_t pair_contacts = contacts_.size();
    particle_block_contacts<D>(particles.x, particles.r, block_nodes.x, facets_,
                               candidates_.particle_facet, contact_tolerance, block_hits_);
    if constexpr (bonding_contact_law<Law, D>) add_intact_bonds();
    for (const auto& bc : block_hits_) {
      active_contact<D> c{{bc.particle, bc.cell, contact_kind::particle_block},
                          bc.hit.normal,
                          bc.hit.point,
                          -bc.hit.gap};
      c.nodes = bc.nodes;
      c.weights = bc.hit.weights;
      c.node_count = bc.hit.node_count;
      contacts_.push_back(c);
    }
    const auto by_key = [](const active_contact<D>& x, const active_contact<D>& y) {
      return x.key < y.key;
    };
    // Pair contacts follow the sorted candidates; only bonds or block contacts need a sort.
    if (contacts_.size() != pair_contacts &&
        !std::is_sorted(contacts_.begin(), contacts_.end(), by_key))
      std::sort(contacts_.begin(), contacts_.end(), by_key);
    keys_.clear();
    for (const auto& c : contacts_) keys_.push_back(c.key);
    history_.merge(keys_);
    index_contacts_by_particle();
    detected_ = true;
  }

  /// CSR lists of the contacts of every particle, ascending (the fixed gather order); entry
  /// 2c takes +F of contact c, entry 2c + 1 (particle a of a pair) takes −F.
  void index_contacts_by_particle() {
    const auto n = static_cast<std::size_t>(particles.size());
    by_particle_offset_.assign(n + 1, 0);
    for (const auto& c : contacts_) {
      ++by_particle_offset_[static_cast<std::size_t>(c.key.a) + 1];
      if (c.key.kind != contact_kind::particle_block)
        ++by_particle_offset_[static_cast<std::size_t>(c.key.b) + 1];
    }
    for (std::size_t i = 1; i <= n; ++i) by_particle_offset_[i] += by_particle_offset_[i - 1];
    by_particle_.resize(static_cast<std::size_t>(by_particle_offset_[n]));
    fill_.assign(by_particle_offset_.begin(), by_particle_offset_.end() - 1);
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const active_contact<D>& c = contacts_[i];
      const auto slot = static_cast<index>(2 * i);
      if (c.key.kind == contact_kind::particle_block) {
        by_particle_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(c.key.a)]++)] = slot;
      } else {
        by_particle_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(c.key.a)]++)] =
            slot + 1;
        by_particle_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(c.key.b)]++)] = slot;
      }
    }
  }

  /// Bonded pairs that the geometric detection did not find (they are apart but still held).
  void add_intact_bonds() {
    const std::size_t detected = contacts_.size();
    const auto keys = history_.keys();
    for (std::size_t h = 0; h < keys.size(); ++h) {
      const contact_key& key = keys[h];
      if (key.kind != contact_kind::particle_particle) continue;
      if (!Law::template intact<D>(history_.state(static_cast<index>(h)))) continue;
      const auto end = contacts_.begin() + static_cast<std::ptrdiff_t>(detected);
      const auto it = std::lower_bound(
          contacts_.begin(), end, key,
          [](const active_contact<D>& c, const contact_key& k) { return c.key < k; });
      const bool found = it != end && it->key == key;
      if (found) continue;
      const vec<D> xa = particles.x[key.a], xb = particles.x[key.b];
      const vec<D> d = xb - xa;
      const double dist = d.norm();
      require(dist > 0.0, "bonded particles ", key.a, " and ", key.b, " have coincident centres");
      const vec<D> n = d / dist;
      const double gap = dist - particles.r[key.a] - particles.r[key.b];
      contacts_.push_back({key, n, (xa + (particles.r[key.a] + 0.5 * gap) * n).eval(), -gap});
    }
  }

  double dt_ = 0.0;
  double kick_ = 0.5;  // the first step starts from rest
  bool detected_ = false;
  int materials_ = 0;
  std::vector<params> table_;
  std::vector<char> set_;
  std::vector<std::array<index, D + 1>> cells_;
  std::vector<int> cell_material_;
  std::vector<facet<D>> facets_;
  std::vector<aabb<D>> boxes_;
  candidate_pairs<D> candidates_;
  std::vector<particle_block_contact<D>> block_hits_;
  std::vector<active_contact<D>> contacts_;
  std::vector<contact_key> keys_;
  std::vector<contact_force<D>> forces_;
  std::vector<angular<D>> torque_;  // two slots per contact (see step_with)
  std::vector<index> by_particle_offset_, by_particle_, fill_;
  periodic_images<D> images_;
  std::vector<periodic_pair<D>> pair_candidates_;
  contact_history<state> history_;
};

}  // namespace bpcm
