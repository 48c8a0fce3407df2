#pragma once
/// \file
/// Stable time step of the particles and block nodes (docs/theory.md §2.3) and the report of
/// which entity sets it (docs/conventions.md, "Time step"). Each contact is a spring k between two
/// bodies; the largest eigenvalue of M^{-½} K M^{-½} is bounded (Gershgorin) by
///
///   λ_i = Σ_contacts k (1/m_i + 1/√(m_i m_j))      (the second term is 0 against a block)
///
/// for the normal springs, and by the same sum times (1 + m r²/I) for the tangential springs when
/// particles rotate (a tangential spring at lever arm r also turns the body: 3k/m for a disc,
/// 3.5k/m for a sphere). The central-difference limit is Δt_crit = 2/√(max λ); for a single
/// contact against a wall this is exactly 2√(m/k).
///
/// Every spring is booked in its class (particle contacts, particle–block contacts, block–block
/// springs), so that the report can give each class's own limit 2/√(max_i λ_i^class) beside the
/// combined one, which sums the classes on each entity. Contacts that may form (one with a block
/// and one with an equal particle, for a particle in flight) are a class of their own that
/// bounds λ_i from below instead of adding to it.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/step_limit.hpp"

namespace bpcm {

/// Accumulates per-entity bounds λ_i by class and reports Δt_crit, combined and per class.
class stable_step_bound {
 public:
  explicit stable_step_bound(std::size_t entities, step_entity kind = step_entity::particle)
      : kind_(kind), total_(entities, 0.0) {}

  /// A spring `k` of class `c` on entity i (mass m_i, inertia factor r²m/I = `lever`) against a
  /// partner of mass m_j (infinity for a block or a prescribed body).
  void add(step_class c, std::size_t i, double m_i, double m_j, double k, double lever = 0.0) {
    const double coupling = std::isfinite(m_j) ? 1.0 / std::sqrt(m_i * m_j) : 0.0;
    add_rate(c, i, (1.0 + lever) * k * (1.0 / m_i + coupling));
  }

  /// Adds λ directly (a spring's share on a block node, Σ 2 w k / m).
  void add_rate(step_class c, std::size_t i, double lambda) {
    total_[i] += lambda;
    book(c, i, lambda, true);
  }

  /// Makes λ_i at least that of one spring `k` against a block (a contact that may form).
  void at_least(std::size_t i, double m_i, double k, double lever = 0.0) {
    const double l = (1.0 + lever) * k / m_i;
    book(step_class::forming_contacts, i, l, false);
  }

  /// 2/√(max λ); infinity when nothing is loaded by a spring.
  double critical() const { return combined().critical; }

  /// The combined limit and the entity with the largest λ (`body_of(i)` gives its body).
  template <class BodyOf>
  step_limit combined(BodyOf body_of) const {
    std::size_t arg = 0;
    double l = 0.0;
    for (std::size_t i = 0; i < total_.size(); ++i) {
      const double v = lambda(i);
      if (v > l) l = v, arg = i;
    }
    return limit(l, arg, body_of);
  }
  step_limit combined() const {
    return combined([](std::size_t) { return index{-1}; });
  }

  /// The limit of class `c` alone: 2/√(max_i λ_i^c).
  template <class BodyOf>
  step_limit of(step_class c, BodyOf body_of) const {
    const auto& v = by_class_[static_cast<std::size_t>(c)];
    std::size_t arg = 0;
    double l = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] > l) l = v[i], arg = i;
    return limit(l, arg, body_of);
  }

  /// The class with the largest share of entity i's λ (the forming class when it sets λ_i).
  step_class dominant(std::size_t i) const {
    const auto& forming = by_class_[static_cast<std::size_t>(step_class::forming_contacts)];
    if (!forming.empty() && forming[i] > total_[i]) return step_class::forming_contacts;
    step_class best = step_class::particle_contacts;
    double share = -1.0;
    for (int c = 1; c < step_class_count; ++c) {
      if (c == static_cast<int>(step_class::forming_contacts)) continue;
      const auto& v = by_class_[static_cast<std::size_t>(c)];
      if (!v.empty() && v[i] > share) share = v[i], best = static_cast<step_class>(c);
    }
    return best;
  }

  /// Forgets entity i's springs (a decomposed model's ghost, whose bound is its owner's).
  void drop(std::size_t i) {
    total_[i] = 0.0;
    for (auto& v : by_class_)
      if (!v.empty()) v[i] = 0.0;
  }

  /// λ_i: the sum over the present springs, at least the largest spring that may form.
  double lambda(std::size_t i) const {
    const auto& forming = by_class_[static_cast<std::size_t>(step_class::forming_contacts)];
    return forming.empty() ? total_[i] : std::max(total_[i], forming[i]);
  }

 private:
  void book(step_class c, std::size_t i, double l, bool sum) {
    auto& v = by_class_[static_cast<std::size_t>(c)];
    if (v.empty()) v.assign(total_.size(), 0.0);
    v[i] = sum ? v[i] + l : std::max(v[i], l);
  }

  template <class BodyOf>
  step_limit limit(double l, std::size_t arg, BodyOf body_of) const {
    step_limit s;
    if (l <= 0.0) return s;
    s.critical = 2.0 / std::sqrt(l);
    s.kind = kind_;
    s.entity = static_cast<index>(arg);
    s.body = body_of(arg);
    return s;
  }

  step_entity kind_;
  std::vector<double> total_;  // Σ of the present springs' λ, all classes
  std::array<std::vector<double>, step_class_count> by_class_;
};

/// Which entity sets the time step, its limit, and the limit of every class
/// (model::time_step_report(); printed by the examples at start and at every re-estimate).
struct time_step_report {
  double time_step = 0.0;       ///< the stable step: the smaller of the two products below
  double element_safety = 0.0;  ///< factor on the element limit
  double contact_safety = 0.0;  ///< factor on the spring limit
  step_limit elements;          ///< the live elements' stable step
  step_limit springs;           ///< the combined spring bound (particles and block nodes)
  step_class governing = step_class::block_elements;  ///< the class that sets the step
  step_limit governing_entity;                        ///< and its entity
  std::array<step_limit, step_class_count> classes;   ///< each class alone
  /// Multi-rate split (model_settings::node_substeps, docs/conventions.md "Multi-rate
  /// stepping"): the block nodes take `substeps` steps of `node_step` per step of the particles.
  /// One substep: a single rate, `node_step` = `time_step`.
  int substeps = 1;
  double node_step = 0.0;
  /// The steps each rate allows on its own (with the safety factors): the block rate from the
  /// elements and the block–block springs, the particle rate from the particles' springs and the
  /// particle–block springs on the nodes (these act at the particles' rate).
  double block_rate_step = 0.0;
  double particle_rate_step = 0.0;

  /// "time step 2.1e-05 s = 0.5 x 4.2e-05 s, set by particle 17 (particle contacts)", then one
  /// line per class.
  std::string to_string() const {
    std::string out;
    char line[256];
    const double factor = governing == step_class::block_elements ? element_safety : contact_safety;
    // A multi-rate step set by the block rate is n of its substeps.
    const bool by_block_rate = substeps > 1 && (governing == step_class::block_elements ||
                                                governing == step_class::block_springs);
    std::string times;
    if (by_block_rate) times = std::to_string(substeps) + " x ";
    std::snprintf(line, sizeof line, "time step %.4g s = %s%.3g x %.4g s, set by %s %lld",
                  time_step, times.c_str(), factor, governing_entity.critical,
                  step_entity_name(governing_entity.kind),
                  static_cast<long long>(governing_entity.entity));
    out += line;
    if (governing_entity.body >= 0) {
      std::snprintf(line, sizeof line, " of body %lld",
                    static_cast<long long>(governing_entity.body));
      out += line;
    }
    out += " (";
    out += step_class_name(governing);
    out += ")\n";
    if (substeps > 1) {
      std::snprintf(line, sizeof line,
                    "  multi-rate: block nodes take %d substeps of %.4g s (block rate %.4g s, "
                    "particle rate %.4g s)\n",
                    substeps, node_step, block_rate_step, particle_rate_step);
      out += line;
    } else if (std::isfinite(block_rate_step) && std::isfinite(particle_rate_step) &&
               block_rate_step > 0.0 && particle_rate_step > 0.0) {
      std::snprintf(line, sizeof line, "  one rate (block rate %.4g s, particle rate %.4g s)\n",
                    block_rate_step, particle_rate_step);
      out += line;
    }
    for (int c = 0; c < step_class_count; ++c) {
      const step_limit& l = classes[static_cast<std::size_t>(c)];
      std::snprintf(line, sizeof line, "  %-24s ", step_class_name(static_cast<step_class>(c)));
      out += line;
      if (!l.bounded()) {
        out += "none\n";
        continue;
      }
      std::snprintf(line, sizeof line, "%.4g s at %s %lld", l.critical, step_entity_name(l.kind),
                    static_cast<long long>(l.entity));
      out += line;
      if (l.body >= 0) {
        std::snprintf(line, sizeof line, " of body %lld", static_cast<long long>(l.body));
        out += line;
      }
      out += "\n";
    }
    return out;
  }
};

}  // namespace bpcm
