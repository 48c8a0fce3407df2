#pragma once
/// \file
/// The block–block contacts of the coupled model: CDEM semi-springs (and semi-edges in 3D)
/// between the free facets of different bodies, or across faces opened by deleted elements
/// (couple/semi_spring.hpp for the geometry, docs/theory.md §5). One object holds the springs of
/// the current facets, the contacts of the last detection with their keyed history, the bonded
/// body pairs waiting for their first contacts, and the semi-spring broad phase with its Verlet
/// skin; the model owns the nodes, facets and materials and passes them in as a `block_scene`.
///
/// A step: detect() finds the contacts at x^n (candidates through the skin, then the geometry),
/// keys them (mother facet and spring, son facet), merges the history, bonds the first contacts
/// of bonded body pairs and starts stale ones unloaded (couple/unloaded_start.hpp); forces()
/// evaluates the law for every contact on threads, one slot each, and adds the forces to the
/// mother and son nodes in contact order, so that every node's sum has a fixed order.

#include <algorithm>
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
#include "bpcm/couple/interface_mass.hpp"
#include "bpcm/couple/semi_spring.hpp"
#include "bpcm/couple/unloaded_start.hpp"
#include "bpcm/detect/candidates.hpp"
#include "bpcm/detect/verlet.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

/// What the block–block contacts act on: the block nodes (positions, half-step velocities,
/// masses; the contact forces are added to theirs), the free facets, for every facet the local
/// node of its cell that it leaves out, the cells, the body of every cell and the contact
/// material of every body.
template <int D>
struct block_scene {
  node_store<D>& nodes;
  const std::vector<facet<D>>& facets;
  const std::vector<int>& facet_local;
  const std::vector<std::array<index, D + 1>>& cells;
  const std::vector<int>& cell_body;
  const std::vector<int>& body_material;
};

template <int D, class Law, class BroadPhase>
requires contact_law<Law, D> && broad_phase<BroadPhase, D>
class block_contact_set {
 public:
  using params = typename Law::params;
  using state = typename Law::template state<D>;

  double contact_tolerance = 0.0;  ///< paper Eq. 2
  double indent = 0.05;            ///< η: semi-springs sit at v + η(c − v)
  double penalty = 1.0;            ///< κ in k_n = κ E/h
  double skin_width = 0.0;         ///< Verlet skin of the semi-spring broad phase (0: none)

  // The state a checkpoint saves: the springs of the current facets and the contact history.
  std::vector<semi_spring<D>> springs;
  contact_history<state> history;

  /// The springs of a new facet list (after a replacement); the candidates are found again.
  void make_springs(const std::vector<vec<D>>& x, const std::vector<facet<D>>& facets) {
    springs = make_semi_springs<D>(x, facets, indent);
    skin_.invalidate();
  }

  /// The next detection makes the new contacts between bodies a and b bonded (a cemented joint).
  void bond_bodies(index a, index b) { bonded_bodies_.push_back({std::min(a, b), std::max(a, b)}); }

  const std::vector<block_contact<D>>& contacts() const { return contacts_; }
  /// The force of every contact of the last forces() on its mother (the son takes the opposite).
  const std::vector<vec<D>>& contact_forces() const { return force_; }
  /// Contacts of the last detection that started fresh (not carried on from a vanished one).
  std::size_t formed() const { return history.started(); }
  /// Broad-phase runs of the semi-springs so far.
  long long broad_phase_runs() const { return rebuilds_; }

  /// The contacts at the current positions, keyed, with their history.
  void detect(block_scene<D> s, const contact_table<params>& table) {
    contacts_.clear();
    if (s.facets.empty()) return;
    check_cached_facets(s.facets);
    // Semi-spring points as spheres in a broad phase. Their radius is half the facet size: it
    // only widens the candidate set (the geometry below decides), and it keeps a cell-mapping
    // grid at the scale of the facets.
    spring_x_.resize(springs.size());
    spring_r_.resize(springs.size());
    for (std::size_t i = 0; i < springs.size(); ++i) {
      const facet<D>& f = s.facets[springs[i].facet];
      spring_x_[i] = facet_point<D>(s.nodes.x, f, springs[i].weights);
      spring_r_[i] = 0.5 * std::pow(springs[i].area * D, 1.0 / std::max(D - 1, 1));
    }
    facet_boxes<D>(s.nodes.x, s.facets, boxes_);
    find_candidates(s, std::max(contact_tolerance, 0.0));
    const double inf = std::numeric_limits<double>::infinity();
    semi_spring_contacts<D>(s.nodes.x, s.facets, s.cell_body, springs, candidates_.particle_facet,
                            contact_tolerance, inf, contacts_);
    if constexpr (D == 3) {
      facet_pairs_.clear();
      for (const auto& [sp, f] : candidates_.particle_facet)
        facet_pairs_.emplace_back(springs[sp].facet, f);
      std::sort(facet_pairs_.begin(), facet_pairs_.end());
      facet_pairs_.erase(std::unique(facet_pairs_.begin(), facet_pairs_.end()), facet_pairs_.end());
      if (!links_ready_) facet_links_ = edge_links(s.facets, s.cell_body), links_ready_ = true;
      ridged_edges(s.nodes.x, s.facets, facet_links_, ridges_);
      semi_edge_contacts(s.nodes.x, s.facets, s.cell_body, ridges_, facet_pairs_, inf, contacts_);
    }
    // Drop contacts deeper than half the son cell's height (a spring that crossed to the far
    // side of a thin son body) and key the rest: (mother facet · D + spring, son facet) for a
    // semi-spring, (mother facet, son facet) for a semi-edge, facets by (cell, local side).
    keys_.clear();
    order_.clear();
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const auto& c = contacts_[i];
      if (-c.hit.gap > 0.5 * son_altitude(s, static_cast<std::size_t>(c.son_facet))) continue;
      const index mother = facet_id(s, static_cast<std::size_t>(c.mother_facet));
      const index son = facet_id(s, static_cast<std::size_t>(c.son_facet));
      if (c.spring != no_index)
        order_.push_back(
            {{mother * D + (c.spring - c.mother_facet * D), son, contact_kind::block_block}, i});
      else
        order_.push_back({{mother, son, contact_kind::block_edge}, i});
    }
    std::sort(order_.begin(), order_.end());
    // Contacts that share a key (none today: one semi-edge per facet pair): keep the deepest.
    sorted_.clear();
    for (const auto& [key, i] : order_) {
      if (!keys_.empty() && keys_.back() == key) {
        if (contacts_[i].hit.gap < sorted_.back().hit.gap) sorted_.back() = contacts_[i];
        continue;
      }
      keys_.push_back(key);
      sorted_.push_back(contacts_[i]);
    }
    contacts_.swap(sorted_);
    if constexpr (contact_law_traits<Law, D>::bondable) hold_open_bonds(s);
    history.merge(keys_, [&](std::size_t i, std::size_t, const contact_key& before) {
      return moved_on(s, before, contacts_[i]);
    });
    if constexpr (contact_law_traits<Law, D>::bondable) bond_first_contacts(s, table);
    for (std::size_t i = 0; i < contacts_.size(); ++i)
      if (-contacts_[i].hit.gap > stale_overlap * mother_size(s, contacts_[i]))
        start_unloaded<Law, D>(history.state(static_cast<index>(i)));
  }

  /// Every contact's force through the law (threads, one slot each), then added to the nodes of
  /// the mother (+) and the son (−) in contact order. When a dashpot acts (a damping policy's or
  /// a contact restitution e < 1), the reduced masses are first replaced by each contact's
  /// share of its interface (couple/interface_mass.hpp).
  template <class Damp>
  void forces(block_scene<D> s, const contact_table<params>& table, double dt, const Damp& damp) {
    const auto nc = static_cast<std::ptrdiff_t>(contacts_.size());
    force_.resize(contacts_.size());
    const bool damped = contact_damping_policy<Damp> || restitution_in(table);
    if (damped && nc > 0) {
      kin_.resize(contacts_.size());
      kn_.resize(contacts_.size());
      BPCM_PARALLEL_FOR(nc)
      for (std::ptrdiff_t i = 0; i < nc; ++i) {
        const auto u = static_cast<std::size_t>(i);
        kin_[u] = kinematics(s, contacts_[u], dt);
        kn_[u] = Law::template stiffness<D>(params_of(s, table, contacts_[u]), kin_[u]).normal;
      }
      interface_reduced_masses<D>(
          s.nodes, std::span<const facet<D>>(s.facets),
          std::span<const std::array<index, D + 1>>(s.cells), std::span<const int>(s.cell_body),
          static_cast<int>(s.body_material.size()), std::span<const block_contact<D>>(contacts_),
          std::span<const double>(kn_), std::span<contact_kinematics<D>>(kin_),
          [&](index f) { return body_of(s, f); }, interface_scratch_);
    }
    BPCM_PARALLEL_FOR(nc)
    for (std::ptrdiff_t i = 0; i < nc; ++i) {
      const block_contact<D>& c = contacts_[static_cast<std::size_t>(i)];
      const params& p = params_of(s, table, c);
      contact_kinematics<D> k = damped ? kin_[static_cast<std::size_t>(i)] : kinematics(s, c, dt);
      if constexpr (contact_damping_policy<Damp>)
        k.normal_dashpot =
            damp.normal_dashpot(kn_[static_cast<std::size_t>(i)], k.reduced_mass, dt);
      force_[static_cast<std::size_t>(i)] =
          Law::template force<D>(p, history.state(static_cast<index>(i)), k).force;
    }
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const block_contact<D>& c = contacts_[i];
      const facet<D>& mother = s.facets[c.mother_facet];
      const facet<D>& son = s.facets[c.son_facet];
      for (int j = 0; j < D; ++j) {
        s.nodes.f[mother.nodes[j]] += c.hit.mother_weights[j] * force_[i];
        s.nodes.f[son.nodes[j]] -= c.hit.target_weights[j] * force_[i];
      }
    }
  }

  /// Adds Σ 2 w (k_n + k_t) / m of every contact to the free nodes it joins (the Gershgorin
  /// bound of core/time_step.hpp on the nodes).
  void add_springs(block_scene<D> s, const contact_table<params>& table,
                   stable_step_bound& nodes) const {
    const auto add = [&](index n, double w, double k) {
      if (s.nodes.m[n] > 0.0 && !s.nodes.fully_fixed(n))
        nodes.add_rate(step_class::block_springs, static_cast<std::size_t>(n),
                       2.0 * w * k / s.nodes.m[n]);
    };
    for (const block_contact<D>& c : contacts_) {
      const contact_stiffness st =
          Law::template stiffness<D>(params_of(s, table, c), kinematics(s, c, 0.0));
      const double k = st.normal + st.tangential;
      for (int j = 0; j < D; ++j) {
        add(s.facets[c.mother_facet].nodes[j], c.hit.mother_weights[j], k);
        add(s.facets[c.son_facet].nodes[j], c.hit.target_weights[j], k);
      }
    }
  }

  /// Kinematics of a contact: body 1 is the son (target) facet, body 2 the mother's semi-spring
  /// or semi-edge; the spring has the tributary area A_s and the length L = h/κ (spring_length),
  /// so K = E A_s/L. Each side's mass is Σ w m over its nodes, infinite when a weighted node is
  /// fully fixed (it does not move whatever the force); m* is the finite side's mass against an
  /// infinite one, and 0 (no dashpot) between two immovable sides.
  contact_kinematics<D> kinematics(block_scene<D> s, const block_contact<D>& c, double dt) const {
    const facet<D>& mother = s.facets[c.mother_facet];
    const facet<D>& son = s.facets[c.son_facet];
    vec<D> vm = vec<D>::Zero(), vs = vec<D>::Zero();
    double mm = 0.0, ms = 0.0;
    bool mother_fixed = false, son_fixed = false;
    for (int j = 0; j < D; ++j) {
      vm += c.hit.mother_weights[j] * s.nodes.v[mother.nodes[j]];
      vs += c.hit.target_weights[j] * s.nodes.v[son.nodes[j]];
      mm += c.hit.mother_weights[j] * s.nodes.m[mother.nodes[j]];
      ms += c.hit.target_weights[j] * s.nodes.m[son.nodes[j]];
      mother_fixed =
          mother_fixed || (c.hit.mother_weights[j] > 0.0 && s.nodes.fully_fixed(mother.nodes[j]));
      son_fixed = son_fixed || (c.hit.target_weights[j] > 0.0 && s.nodes.fully_fixed(son.nodes[j]));
    }
    contact_kinematics<D> k;
    k.kind = contact_kind::block_block;
    k.normal = c.hit.normal;
    k.overlap = -c.hit.gap;
    k.du = (vm - vs) * dt;
    k.dt = dt;
    k.area = c.area;
    k.spring_length = spring_length(s, c);
    if (mother_fixed || son_fixed)
      k.reduced_mass = mother_fixed ? (son_fixed ? 0.0 : ms) : mm;
    else
      k.reduced_mass = (mm > 0.0 && ms > 0.0) ? mm * ms / (mm + ms) : std::max(mm, ms);
    return k;
  }

  const params& params_of(block_scene<D> s, const contact_table<params>& table,
                          const block_contact<D>& c) const {
    return table.at(s.body_material[static_cast<std::size_t>(body_of(s, c.mother_facet))],
                    s.body_material[static_cast<std::size_t>(body_of(s, c.son_facet))]);
  }

 private:
  static int body_of(block_scene<D> s, index facet) {
    return s.cell_body[static_cast<std::size_t>(s.facets[facet].cell)];
  }

  /// Whether some contact parameters carry a restitution e < 1 (a law with a damping ratio ζ).
  static bool restitution_in(const contact_table<params>& table) {
    if constexpr (contact_law_traits<Law, D>::restitution_ratio) {
      for (std::size_t i = 0; i < table.entries().size(); ++i)
        if (table.entries_set()[i] && table.entries()[i].zeta > 0.0) return true;
    }
    return false;
  }

  /// The mother facet's size h: its length in 2D, the square root of its area in 3D.
  static double mother_size(block_scene<D> s, const block_contact<D>& c) {
    return facet_size<D>(s.nodes.x, s.facets[c.mother_facet]);
  }

  /// The spring length L = h/κ of a semi-spring contact, with h the smaller of the mother and son
  /// facet sizes
  /// (length in 2D, square root of the area in 3D). Both sides of an interface then see the same
  /// h, so every spring's stiffness E A_s/L is proportional to its share A_s of the interface
  /// area, as its strengths T A_s and C A_s are (Eqs. 19–21): all springs of a uniformly opened
  /// or sheared bonded interface reach their strength at the same displacement T L/E or C L/G,
  /// whatever the two meshes. With h from the mother alone, the springs of the finer side took
  /// the same stiffness for a smaller strength, broke first and unzipped the interface well
  /// below T·A (docs/coupling.md, "Bonded interfaces"). A semi-edge takes the mother's size: it
  /// is the facet whose edge dips into the son (semi_edge_contacts), so a bed's mesh does not
  /// change the stiffness of a block edge pressed into it.
  double spring_length(block_scene<D> s, const block_contact<D>& c) const {
    if (c.spring == no_index) return mother_size(s, c) / penalty;
    return std::min(mother_size(s, c), facet_size<D>(s.nodes.x, s.facets[c.son_facet])) / penalty;
  }

  /// Whether a new contact `now` continues the vanished contact `before` of the same spring (or
  /// semi-edge of the same mother facet): it moved on to a son facet that shares a node with the
  /// one it touched, which still exists. Its shear force carries on (the law turns it into the
  /// new plane) instead of starting from zero at every son facet boundary, which let a block on
  /// a finely meshed bed slide too fast.
  bool moved_on(block_scene<D> s, const contact_key& before, const block_contact<D>& now) {
    const index old_son = facet_of_id(s, before.b);
    if (old_son == no_index) return false;
    const auto& was = s.facets[static_cast<std::size_t>(old_son)].nodes;
    for (index n : s.facets[static_cast<std::size_t>(now.son_facet)].nodes)
      if (std::find(was.begin(), was.end(), n) != was.end()) return true;
    return false;
  }

  /// The intact bonds of the last detection that this one did not find (their gap opened beyond
  /// the tolerance, or the spring's projection left the son facet) stay contacts: a bond holds in
  /// tension until Eq. 19 or Eq. 20 breaks it. Their geometry is evaluated on the same mother
  /// spring (or semi-edge pair) and son facet without the tolerance; a projection outside the
  /// son facet is clamped onto it. A bond whose facets no longer exist (a replaced element) is
  /// gone. Inserted into the sorted contact and key lists.
  void hold_open_bonds(block_scene<D> s) {
    const auto old_keys = history.keys();
    held_keys_.clear();
    held_.clear();
    std::size_t j = 0;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      const contact_key& k = old_keys[i];
      while (j < keys_.size() && keys_[j] < k) ++j;
      if (j < keys_.size() && keys_[j] == k) continue;
      if (!Law::template intact<D>(history.state(static_cast<index>(i)))) continue;
      auto c = held_contact(s, k);
      if (!c) continue;
      held_keys_.push_back(k);
      held_.push_back(*c);
    }
    if (held_.empty()) return;
    merged_keys_.clear();
    sorted_.clear();
    std::size_t a = 0, b = 0;
    while (a < keys_.size() || b < held_keys_.size()) {
      const bool take_held =
          a == keys_.size() || (b < held_keys_.size() && held_keys_[b] < keys_[a]);
      merged_keys_.push_back(take_held ? held_keys_[b] : keys_[a]);
      sorted_.push_back(take_held ? held_[b++] : contacts_[a++]);
    }
    keys_.swap(merged_keys_);
    contacts_.swap(sorted_);
  }

  /// The geometry of the bond `k` at the current positions, or none if its facets are gone.
  std::optional<block_contact<D>> held_contact(block_scene<D> s, const contact_key& k) {
    const index fm = facet_of_id(s, k.kind == contact_kind::block_block ? k.a / D : k.a);
    const index fs = facet_of_id(s, k.b);
    if (fm == no_index || fs == no_index) return std::nullopt;
    const facet<D>& mother = s.facets[fm];
    const facet<D>& son = s.facets[fs];
    const vec<D> n = facet_normal<D>(s.nodes.x, son);
    if (k.kind == contact_kind::block_block) {
      const index sp = fm * D + k.a % D;
      require(springs[sp].facet == fm, "block contacts: semi-spring ", sp,
              " does not belong to facet ", fm, " (springs out of date)");
      const vec<D> p = facet_point<D>(s.nodes.x, mother, springs[sp].weights);
      block_hit<D> hit{n, (p - s.nodes.x[son.nodes[0]]).dot(n), vec<D>::Zero(), springs[sp].weights,
                       clamped_projection(s.nodes.x, son, p)};
      hit.target_point = facet_point<D>(s.nodes.x, son, hit.target_weights);
      return block_contact<D>{
          fm, fs, sp, 2.0 * springs[sp].area * interface_share<D>(s.nodes.x, mother, son), hit};
    } else if constexpr (D == 3) {
      edge_hits_.clear();
      const double inf = std::numeric_limits<double>::infinity();
      // ridges_ is this detection's (detect() sets it before it holds the open bonds)
      semi_edge_contacts(s.nodes.x, s.facets, s.cell_body, ridges_, {{fm, fs}}, inf, edge_hits_);
      if (edge_hits_.empty()) return std::nullopt;
      return *std::min_element(edge_hits_.begin(), edge_hits_.end(),
                               [](const auto& x, const auto& y) { return x.hit.gap < y.hit.gap; });
    }
    return std::nullopt;
  }

  /// Weights of the point of facet f closest to the projection of p on its plane, by clamping
  /// (2D: the edge parameter to [0, 1]; 3D: negative barycentric weights to 0, renormalised).
  static std::array<double, D> clamped_projection(const std::vector<vec<D>>& x, const facet<D>& f,
                                                  const vec<D>& p) {
    std::array<double, D> w{};
    const vec<D>& t0 = x[f.nodes[0]];
    if constexpr (D == 2) {
      const vec<D> e = x[f.nodes[1]] - t0;
      const double t = std::clamp((p - t0).dot(e) / e.squaredNorm(), 0.0, 1.0);
      w = {1.0 - t, t};
    } else {
      w = triangle_weights({t0, x[f.nodes[1]], x[f.nodes[2]]}, p);
    }
    return w;
  }

  /// The facet of stable id `id` in the current list, or no_index.
  index facet_of_id(block_scene<D> s, index id) {
    if (facet_ids_.size() != s.facets.size()) {
      facet_ids_.clear();
      for (std::size_t f = 0; f < s.facets.size(); ++f)
        facet_ids_.push_back({facet_id(s, f), static_cast<index>(f)});
      std::sort(facet_ids_.begin(), facet_ids_.end());
    }
    const auto it =
        std::lower_bound(facet_ids_.begin(), facet_ids_.end(), std::pair<index, index>{id, -1});
    return it != facet_ids_.end() && it->first == id ? it->second : no_index;
  }

  /// A stable id of facet f: (cell, local facet).
  static index facet_id(block_scene<D> s, std::size_t f) {
    return s.facets[f].cell * (D + 1) + static_cast<index>(s.facet_local[f]);
  }

  /// Height of the son cell over its facet f: the distance from the cell's opposite node to the
  /// facet plane.
  static double son_altitude(block_scene<D> s, std::size_t f) {
    const facet<D>& fc = s.facets[f];
    const vec<D>& opposite =
        s.nodes.x[s.cells[static_cast<std::size_t>(fc.cell)][s.facet_local[f]]];
    return std::abs((opposite - s.nodes.x[fc.nodes[0]]).dot(facet_normal<D>(s.nodes.x, fc)));
  }

  /// Makes the new contacts between body pairs named by bond_bodies() bonded, once.
  void bond_first_contacts(block_scene<D> s, const contact_table<params>& table) {
    if (bonded_bodies_.empty()) return;
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const block_contact<D>& c = contacts_[i];
      const index ma = body_of(s, c.mother_facet), sb = body_of(s, c.son_facet);
      const std::pair<index, index> pair{std::min(ma, sb), std::max(ma, sb)};
      if (std::find(bonded_bodies_.begin(), bonded_bodies_.end(), pair) == bonded_bodies_.end())
        continue;
      state& st = history.state(static_cast<index>(i));
      if constexpr (contact_law_traits<Law, D>::has_started_flag)
        if (st.started) continue;  // already loaded: bond_bodies() came after it formed
      st = Law::template bonded_state<D>(params_of(s, table, c));
    }
    bonded_bodies_.clear();
  }

  /// Whether `facets` is the list the cached candidates were found on (a replacement, or a
  /// checkpoint read into the model, changes it); if not, they are found again.
  void check_cached_facets(const std::vector<facet<D>>& facets) {
    const bool same = std::equal(facets.begin(), facets.end(), cached_facets_.begin(),
                                 cached_facets_.end(), [](const facet<D>& x, const facet<D>& y) {
                                   return x.cell == y.cell && x.nodes == y.nodes;
                                 });
    if (same) return;
    skin_.invalidate();
    cached_facets_ = facets;
    facet_ids_.clear();
    links_ready_ = false;
  }

  /// The candidates a fresh broad phase gives at `margin`, through the Verlet skin
  /// (verlet_skin > 0): the cache holds the candidates found with margin + skin where the skin
  /// last recorded the spring points and block nodes; while none of them has moved more than
  /// skin/2 every pair that the box test at `margin` passes now is in the cache
  /// (detect/verlet.hpp), so keeping the cached pairs that pass it gives exactly the broad
  /// phase's list, in its sorted order. The geometry after it sees the same candidates whatever
  /// the skin.
  void find_candidates(block_scene<D> s, double margin) {
    const double sk = skin_width;
    require(std::isfinite(sk) && sk >= 0.0, "block contacts: verlet_skin must be >= 0, got ", sk);
    const span_of<vec<D>> centres(spring_x_);
    const span_of<double> radii(spring_r_);
    // Facets whose nodes are all fixed: two of one body (a bed, a boundary) cannot touch, and
    // their pairs are dropped from the candidates. A fixed body's springs against its own facets
    // otherwise filled the list every step (a slab of 384 fixed tetrahedra under one moving
    // particle spent 2 ms a step sorting them).
    const bool freed = mark_immobile(s);
    if (sk == 0.0) {
      broad_.find(centres, radii, span_of<aabb<D>>(boxes_), margin, candidates_);
      drop_immobile_self_pairs(s, candidates_);
      ++rebuilds_;
      return;
    }
    if (skin_.skin() != sk) skin_ = verlet_skin<D>(sk);
    if (freed || skin_.needs_rebuild(centres, span_of<vec<D>>(s.nodes.x)) ||
        !std::equal(radii.begin(), radii.end(), cached_radii_.begin(), cached_radii_.end())) {
      broad_.find(centres, radii, span_of<aabb<D>>(boxes_), skin_.margin(margin), cached_);
      drop_immobile_self_pairs(s, cached_);
      cached_immobile_ = immobile_;
      skin_.rebuilt(centres, span_of<vec<D>>(s.nodes.x));
      cached_radii_.assign(radii.begin(), radii.end());
      ++rebuilds_;
    }
    // The box test of the broad-phase contract (detect/candidates.hpp) at the current positions.
    spring_boxes_.resize(centres.size());
    for (std::size_t i = 0; i < centres.size(); ++i)
      spring_boxes_[i] = particle_box<D>(centres[i], radii[i], margin);
    candidates_.clear();
    for (const auto& [a, b] : cached_.particle_particle)
      if (spring_boxes_[a].overlaps(spring_boxes_[b]))
        candidates_.particle_particle.emplace_back(a, b);
    for (const auto& [a, f] : cached_.particle_facet)
      if (spring_boxes_[a].overlaps(boxes_[f])) candidates_.particle_facet.emplace_back(a, f);
  }

  /// Marks the facets whose nodes are all fixed; true if one that was immobile at the last
  /// rebuild of the cache moves now (its dropped pairs are needed again).
  bool mark_immobile(block_scene<D> s) {
    immobile_.assign(s.facets.size(), 1);
    for (std::size_t f = 0; f < s.facets.size(); ++f)
      for (index n : s.facets[f].nodes)
        if (!s.nodes.fully_fixed(n)) immobile_[f] = 0;
    if (cached_immobile_.size() != immobile_.size()) return true;
    for (std::size_t f = 0; f < immobile_.size(); ++f)
      if (cached_immobile_[f] && !immobile_[f]) return true;
    return false;
  }

  void drop_immobile_self_pairs(block_scene<D> s, candidate_pairs<D>& pairs) const {
    const auto body = [&](std::size_t f) { return s.cell_body[s.facets[f].cell]; };
    std::erase_if(pairs.particle_facet, [&](const std::pair<index, index>& c) {
      const auto mother = static_cast<std::size_t>(springs[c.first].facet);
      const auto son = static_cast<std::size_t>(c.second);
      return immobile_[mother] && immobile_[son] && body(mother) == body(son);
    });
  }

  BroadPhase broad_;
  // The Verlet skin's cache. It changes no result, so a checkpoint need not hold it: a model
  // read from one finds the candidates again at its first detection.
  verlet_skin<D> skin_;
  candidate_pairs<D> cached_, candidates_;
  std::vector<double> cached_radii_;
  std::vector<facet<D>> cached_facets_;
  long long rebuilds_ = 0;
  std::vector<aabb<D>> boxes_, spring_boxes_;
  std::vector<vec<D>> spring_x_;
  std::vector<double> spring_r_;
  std::vector<std::pair<index, index>> facet_pairs_;
  // 3D: the facets' edge links (rebuilt when the facets change) and ridged edges at this detection
  std::vector<edge_link> facet_links_;
  bool links_ready_ = false;
  std::vector<std::uint8_t> ridges_;
  std::vector<char> immobile_,
      cached_immobile_;  // per facet: all its nodes fixed (now, at rebuild)
  std::vector<std::pair<contact_key, std::size_t>> order_;
  std::vector<contact_key> keys_;
  std::vector<block_contact<D>> contacts_, sorted_;
  std::vector<vec<D>> force_;               // per contact, on the mother (this step)
  std::vector<contact_kinematics<D>> kin_;  // per contact, when a dashpot acts (this step)
  std::vector<double> kn_;                  // their normal stiffness
  interface_mass_scratch interface_scratch_;
  std::vector<std::pair<index, index>> bonded_bodies_;
  // Open bonds held by hold_open_bonds(), and the (stable id, facet) lookup they use.
  std::vector<contact_key> held_keys_, merged_keys_;
  std::vector<block_contact<D>> held_, edge_hits_;
  std::vector<std::pair<index, index>> facet_ids_;
};

}  // namespace bpcm
