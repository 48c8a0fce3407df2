#pragma once
/// \file
/// CSV monitors of a whole `bpcm::model<Config>` while it runs, each an observer for
/// `model::run_until(t, observers...)` (thinned by `every`, observe/every.hpp): the history of
/// chosen block nodes and particles (point_monitor), of global quantities (global_monitor), and the
/// count of broken bonds that the global monitor reports (bond_tracker, called every step).

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/csv.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

/// Counts bonds that have broken: every contact ever seen intact is remembered; a remembered one
/// that is no longer intact (or gone) is broken. Call it every step (as an observer) so that a
/// bond made and broken between two samples is still counted. Bonds are made before the run and
/// by replacement (the first contacts of generated particles, bonded at the detection after it),
/// so the observer reads every contact state at its first call and at the two calls after each
/// replacement; in between it only remembers the model and reads the states when a count is
/// asked for (intact(), broken(), bonds_made(), ever(): the model must still be alive then).
/// Reading tens of thousands of states every step cost about a fifth of a paper-scale step on 2
/// threads, all of it serial.
class bond_tracker {
 public:
  template <class Model>
  void operator()(const Model& m) {
    const std::size_t replaced = m.replacements.size();
    if (replaced != replacements_) {
      replacements_ = replaced;
      full_updates_ = 2;
    }
    if (full_updates_ > 0) {
      --full_updates_;
      update(m);
      return;
    }
    refresh_ = [this, &m] { update(m); };
  }
  /// Whether the next call reads every contact state (solve/observer.hpp): the first call and
  /// the two after a replacement. Between them a call only remembers the model, to be read when
  /// a count is asked for, so a decomposed run that skips those calls must call this observer,
  /// with the model it then gathers, before anything reads a count (the global monitor after it
  /// in the same run_until does).
  template <class Model>
  bool due(const Model& m) const {
    return full_updates_ > 0 || m.replacements.size() != replacements_;
  }
  /// Reads every contact state of `m` now.
  template <class Model>
  void update(const Model& m) {
    refresh_ = nullptr;
    constexpr int D = Model::D;
    using law = typename Model::contact_law_type;
    intact_now_.clear();
    if constexpr (contact_law_traits<law, D>::bondable) {
      m.visit_pair_history([&](const contact_key& key, const typename Model::state& s) {
        if (law::template intact<D>(s)) intact_now_.push_back(key);
      });
    }
    // Bonds are made rarely (at the start, by replacement) and only break in between: the
    // union is taken only when a bond not seen before is intact.
    const auto less = [](const contact_key& x, const contact_key& y) { return key_less(x, y); };
    if (std::includes(ever_.begin(), ever_.end(), intact_now_.begin(), intact_now_.end(), less))
      return;
    merged_.clear();
    std::set_union(ever_.begin(), ever_.end(), intact_now_.begin(), intact_now_.end(),
                   std::back_inserter(merged_), less);
    ever_.swap(merged_);
  }
  /// Bonds ever seen intact.
  std::size_t bonds_made() const {
    catch_up();
    return ever_.size();
  }
  std::size_t intact() const {
    catch_up();
    return intact_now_.size();
  }
  std::size_t broken() const {
    catch_up();
    return ever_.size() - intact_now_.size();
  }

  /// Every bond seen intact so far, sorted (what a checkpoint keeps).
  const std::vector<contact_key>& ever() const {
    catch_up();
    return ever_;
  }
  /// Continues the count after a restart from the bonds seen intact before the checkpoint; the
  /// next update adds those intact now.
  void resume(std::vector<contact_key> ever) {
    require(std::is_sorted(ever.begin(), ever.end()) &&
                std::adjacent_find(ever.begin(), ever.end()) == ever.end(),
            "bond_tracker: resume needs sorted, unique contact keys");
    ever_ = std::move(ever);
    intact_now_.clear();
    refresh_ = nullptr;
  }

 private:
  /// The update the last observer call left for when a count is read.
  void catch_up() const {
    if (!refresh_) return;
    const std::function<void()> f = std::move(refresh_);
    refresh_ = nullptr;
    f();
  }

  std::vector<contact_key> ever_, intact_now_, merged_;
  std::size_t replacements_ = 0;
  int full_updates_ = 1;  // the first call reads every state
  mutable std::function<void()> refresh_;
};

/// What a monitor column follows: a block node or a particle, by its index in the model's node
/// or particle store (particles are only ever appended, so the index of one stays its own).
struct monitor_target {
  enum class kind : std::uint8_t { node, particle };
  kind what = kind::node;
  index id = 0;
  static monitor_target node(index i) { return {kind::node, i}; }
  static monitor_target particle(index i) { return {kind::particle, i}; }
};

/// CSV history of chosen block nodes and particles: time, then per target its position,
/// displacement and velocity (D components each), in columns named `<label>_x`, `<label>_ux`,
/// `<label>_vx`, ... A particle's displacement is from where it was added (model::particle_x0).
class point_monitor {
 public:
  point_monitor(const std::filesystem::path& path, std::vector<index> nodes,
                std::vector<std::string> labels, int dim)
      : point_monitor(targets_tag{}, path, as_nodes(nodes), std::move(labels), dim, std::nullopt) {}
  /// Continues the history in `path` from its first `keep` bytes (csv_writer's resume).
  point_monitor(const std::filesystem::path& path, std::vector<index> nodes,
                std::vector<std::string> labels, int dim, std::uintmax_t keep)
      : point_monitor(targets_tag{}, path, as_nodes(nodes), std::move(labels), dim, keep) {}
  /// A monitor of block nodes and particles (named, not a constructor overload: a braced list
  /// of node indices would be ambiguous between the two vectors).
  static point_monitor following(const std::filesystem::path& path,
                                 std::vector<monitor_target> targets,
                                 std::vector<std::string> labels, int dim,
                                 std::optional<std::uintmax_t> keep = std::nullopt) {
    return point_monitor(targets_tag{}, path, std::move(targets), std::move(labels), dim, keep);
  }
  const csv_writer& csv() const { return csv_; }

  template <class Model>
  void operator()(const Model& m) {
    std::vector<double> row{m.time};
    auto put = [&](const auto& x, const auto& x0, const auto& v) {
      for (int k = 0; k < dim_; ++k) row.push_back(x[k]);
      for (int k = 0; k < dim_; ++k) row.push_back(x[k] - x0[k]);
      for (int k = 0; k < dim_; ++k) row.push_back(v[k]);
    };
    for (const monitor_target& t : targets_) {
      const index n = t.id;
      if (t.what == monitor_target::kind::node) {
        require(n >= 0 && n < m.blocks.nodes.size(), "point_monitor: node ", n, " does not exist (",
                m.blocks.nodes.size(), " block nodes)");
        put(m.blocks.nodes.x[n], m.blocks.nodes.x0[n], m.blocks.nodes.v[n]);
      } else {
        require(n >= 0 && n < m.particles.size(), "point_monitor: particle ", n,
                " does not exist (", m.particles.size(), " particles)");
        put(m.particles.x[n], m.particle_x0[n], m.particles.v[n]);
      }
    }
    csv_.row(row);
  }

 private:
  struct targets_tag {};
  point_monitor(targets_tag, const std::filesystem::path& path, std::vector<monitor_target> targets,
                const std::vector<std::string>& labels, int dim, std::optional<std::uintmax_t> keep)
      : targets_(std::move(targets)),
        csv_(keep ? csv_writer(path, columns(labels, dim, targets_.size()), *keep)
                  : csv_writer(path, columns(labels, dim, targets_.size()))),
        dim_(dim) {}
  static std::vector<monitor_target> as_nodes(const std::vector<index>& nodes) {
    std::vector<monitor_target> t;
    for (index n : nodes) t.push_back(monitor_target::node(n));
    return t;
  }
  static std::vector<std::string> columns(const std::vector<std::string>& labels, int dim,
                                          std::size_t count) {
    require(labels.size() == count, "point_monitor: ", labels.size(), " labels for ", count,
            " nodes");
    require(dim == 2 || dim == 3, "point_monitor: dimension must be 2 or 3, got ", dim);
    std::vector<std::string> c{"time"};
    const char* axis[] = {"x", "y", "z"};
    for (const auto& l : labels)
      for (const char* q : {"", "u", "v"})
        for (int k = 0; k < dim; ++k) c.push_back(l + "_" + q + axis[k]);
    return c;
  }
  std::vector<monitor_target> targets_;
  csv_writer csv_;
  int dim_;
};

/// CSV history of global quantities: time, kinetic energy, total mass, particle count, live
/// elements, elements replaced, intact and broken bonds (from a bond_tracker that the caller
/// keeps up to date), time step.
class global_monitor {
 public:
  global_monitor(const std::filesystem::path& path, const bond_tracker* bonds = nullptr)
      : bonds_(bonds), csv_(path, columns()) {}
  /// Continues the history in `path` from its first `keep` bytes (csv_writer's resume).
  global_monitor(const std::filesystem::path& path, const bond_tracker* bonds, std::uintmax_t keep)
      : bonds_(bonds), csv_(path, columns(), keep) {}
  const csv_writer& csv() const { return csv_; }

  template <class Model>
  void operator()(const Model& m) {
    csv_.row({m.time, m.kinetic_energy(), m.total_mass(), static_cast<double>(m.particles.size()),
              static_cast<double>(m.live_elements()), static_cast<double>(m.replacements.size()),
              bonds_ ? static_cast<double>(bonds_->intact()) : 0.0,
              bonds_ ? static_cast<double>(bonds_->broken()) : 0.0, m.time_step()});
  }

 private:
  static std::vector<std::string> columns() {
    return {"time",         "kinetic_energy", "total_mass",
            "particles",    "live_elements",  "replaced_elements",
            "intact_bonds", "broken_bonds",   "time_step"};
  }
  const bond_tracker* bonds_;
  csv_writer csv_;
};

}  // namespace bpcm
