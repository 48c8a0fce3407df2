#pragma once
/// \file
/// Output of a whole `bpcm::model<Config>` while it runs: ParaView frames of blocks, particles
/// and (optionally) contacts tied together by one `.pvd` per run, and CSV monitors of chosen
/// block nodes and of global quantities. Everything here is an observer for
/// `model::run_until(t, observers...)`; `every(interval, f)` thins an observer to one call per
/// `interval` of simulated time:
///
///     bpcm::model_frames frames(out, "rsa_slope");
///     bpcm::global_monitor globals(out / "globals.csv");
///     m.run_until(600.0, bpcm::every(6.0, frames), bpcm::every(0.5, globals));
///
/// Field layout (ParaView conventions): vectors have three components (z = 0 in 2D); the stress
/// is a symmetric tensor in ParaView's order xx, yy, zz, xy, yz, xz (the library's Voigt order
/// is xx, yy, zz, yz, zx, xy, core/voigt.hpp), tension positive. Deleted elements stay in the
/// block frames with alive = 0 so that cell ids do not move between frames (use a Threshold on
/// `alive` in ParaView, as scripts/plot_frames.py does).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/csv.hpp"
#include "bpcm/io/vtk.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_kinematics.hpp"

namespace bpcm {

/// An observer that calls `f(model)` at t = start, start + interval, ...: the first step that
/// reaches each sample time calls it once (a step that jumps several sample times calls it once).
/// `F` is a reference when `every` was given an lvalue, so `every(dt, frames)` writes through
/// the caller's `frames` and its frame count stays right.
template <class F>
class sampled {
 public:
  sampled(double interval, F f, double start)
      : interval_(interval), next_(start), f_(std::forward<F>(f)) {
    require(interval > 0.0 && std::isfinite(interval), "every: interval must be > 0, got ",
            interval);
  }
  template <class Model>
  void operator()(Model& m) {
    // Half a step of slack so that a sample time hit to round-off is not missed.
    const double reached = m.time + 0.5 * m.time_step();
    if (reached < next_) return;
    f_(m);
    while (next_ <= reached) next_ += interval_;
  }

 private:
  double interval_, next_;
  F f_;
};

template <class F>
sampled<F> every(double interval, F&& f, double start = 0.0) {
  return sampled<F>(interval, std::forward<F>(f), start);
}

namespace detail {
template <class V>
std::array<double, 3> padded(const V& v) {
  std::array<double, 3> a{0.0, 0.0, 0.0};
  for (int k = 0; k < static_cast<int>(v.size()) && k < 3; ++k) a[k] = v[k];
  return a;
}
inline std::string frame_number(std::size_t i) {
  char buffer[24];  // room for any size_t
  std::snprintf(buffer, sizeof buffer, "%05zu", i);
  return buffer;
}
}  // namespace detail

/// Writes one block frame, one particle frame and (if `contacts`) one contact frame per call,
/// named `<prefix>_blocks_NNNNN.vtu` etc. in `dir`, and registers them in `<prefix>.pvd` as parts
/// 0, 1, 2 of the same time step. An observer itself (one frame per call); `every(dt, frames)`
/// keeps a reference to it.
class model_frames {
 public:
  model_frames(std::filesystem::path dir, std::string prefix, bool contacts = false,
               vtk::precision precision = vtk::precision::float32)
      : dir_(std::move(dir)),
        prefix_(std::move(prefix)),
        contacts_(contacts),
        precision_(precision),
        series_(dir_ / (prefix_ + ".pvd")) {
    std::filesystem::create_directories(dir_);
  }

  template <class Model>
  void operator()(const Model& m) {
    write(m);
  }

  template <class Model>
  void write(const Model& m) {
    const std::string n = detail::frame_number(frames_);
    const auto blocks = dir_ / (prefix_ + "_blocks_" + n + ".vtu");
    const auto particles = dir_ / (prefix_ + "_particles_" + n + ".vtu");
    block_grid(m).write(blocks, precision_);
    particle_grid(m).write(particles, precision_);
    series_.add(m.time, blocks, 0);
    series_.add(m.time, particles, 1);
    if (contacts_) {
      const auto contacts = dir_ / (prefix_ + "_contacts_" + n + ".vtu");
      contact_grid(m).write(contacts, precision_);
      series_.add(m.time, contacts, 2);
    }
    ++frames_;
    times_.push_back(m.time);
  }

  std::size_t frames() const { return frames_; }
  /// The times of the frames written so far (what a checkpoint keeps to resume the series).
  const std::vector<double>& times() const { return times_; }

  /// Continues a series after a restart: frames 0 .. times.size() − 1, written by the run that
  /// was checkpointed, are registered again at their times and the next frame gets the next
  /// number (later frames of the stopped run are overwritten as the run reaches them). Frames
  /// missing from this folder at the start of the series are left out of the .pvd (a restart
  /// into another folder, or a chain of them, lists the frames its folder has); a frame missing
  /// after one that is there is a damaged series and an error.
  void resume(const std::vector<double>& times) {
    require(frames_ == 0, "model_frames: resume before the first frame, ", frames_, " written");
    bool present_before = false;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const std::string n = detail::frame_number(i);
      std::vector<std::filesystem::path> parts{dir_ / (prefix_ + "_blocks_" + n + ".vtu"),
                                               dir_ / (prefix_ + "_particles_" + n + ".vtu")};
      if (contacts_) parts.push_back(dir_ / (prefix_ + "_contacts_" + n + ".vtu"));
      std::size_t present = 0;
      for (const auto& part : parts) present += std::filesystem::exists(part) ? 1 : 0;
      if (present == 0 && !present_before) continue;
      for (const auto& part : parts)
        require(std::filesystem::exists(part), "model_frames: cannot resume the series, frame ", i,
                " (", part.string(), ") is missing");
      for (std::size_t k = 0; k < parts.size(); ++k)
        series_.add(times[i], parts[k], static_cast<int>(k));
      present_before = true;
    }
    frames_ = times.size();
    times_ = times;
  }
  const std::filesystem::path& pvd() const { return series_.path(); }

  /// Blocks: every element (live or deleted) as a triangle / tetrahedron over all block nodes.
  template <class Model>
  static vtk::unstructured_grid block_grid(const Model& m) {
    constexpr int D = Model::D;
    using law = typename Model::block_law_type;
    const auto& nodes = m.blocks.nodes;
    const auto& el = m.blocks.elements;
    vtk::unstructured_grid g;
    vtk::field velocity{"velocity", 3, {}}, displacement{"displacement", 3, {}};
    for (index i = 0; i < nodes.size(); ++i) {
      g.add_point(nodes.x[i]);
      for (double c : detail::padded(nodes.v[i])) velocity.values.push_back(c);
      for (double c : detail::padded((nodes.x[i] - nodes.x0[i]).eval()))
        displacement.values.push_back(c);
    }
    g.add_point_field(std::move(velocity));
    g.add_point_field(std::move(displacement));
    const auto type = D == 2 ? vtk::cell_type::triangle : vtk::cell_type::tetra;
    vtk::field stress{"stress", 6, {}}, alive{"alive", 1, {}}, body{"body", 1, {}};
    vtk::field cohesion{"cohesion", 1, {}}, tension{"tensile_strength", 1, {}};
    vtk::field kappa_s{"plastic_shear_strain", 1, {}}, kappa_t{"plastic_tensile_strain", 1, {}};
    constexpr bool plastic = requires(const typename law::state& s) {
      law::shear_plastic_strain(s);
      law::tensile_plastic_strain(s);
    };
    for (index e = 0; e < el.size(); ++e) {
      g.add_cell(type, el.nodes[e]);
      const auto& s = el.stress[e];
      // Voigt [xx, yy, zz, yz, zx, xy] → ParaView [xx, yy, zz, xy, yz, xz].
      for (int k : {0, 1, 2, 5, 3, 4}) stress.values.push_back(s[k]);
      alive.values.push_back(el.alive[e] ? 1.0 : 0.0);
      body.values.push_back(static_cast<double>(el.body[e]));
      // An elastic law has unlimited strength: written as 0 would read as "failed", so the
      // field holds -1 for "no limit".
      const double c = m.blocks.cohesion(e), t = m.blocks.tensile_strength(e);
      cohesion.values.push_back(std::isfinite(c) ? c : -1.0);
      tension.values.push_back(std::isfinite(t) ? t : -1.0);
      if constexpr (plastic) {
        kappa_s.values.push_back(law::shear_plastic_strain(el.state[e]));
        kappa_t.values.push_back(law::tensile_plastic_strain(el.state[e]));
      }
    }
    for (auto* f : {&stress, &alive, &body, &cohesion, &tension}) g.add_cell_field(std::move(*f));
    if constexpr (plastic) {
      g.add_cell_field(std::move(kappa_s));
      g.add_cell_field(std::move(kappa_t));
    }
    return g;
  }

  /// Particles: one vertex cell per particle.
  template <class Model>
  static vtk::unstructured_grid particle_grid(const Model& m) {
    const auto& p = m.particles;
    vtk::unstructured_grid g;
    vtk::field radius{"radius", 1, {}}, velocity{"velocity", 3, {}};
    vtk::field displacement{"displacement", 3, {}}, spin{"angular_velocity", 3, {}};
    vtk::field origin{"origin_element", 1, {}}, mass{"mass", 1, {}};
    for (index i = 0; i < p.size(); ++i) {
      g.add_point(p.x[i]);
      g.add_cell(vtk::cell_type::vertex, std::array<index, 1>{i});
      radius.values.push_back(p.r[i]);
      mass.values.push_back(p.m[i]);
      for (double c : detail::padded(p.v[i])) velocity.values.push_back(c);
      for (double c : detail::padded((p.x[i] - m.particle_x0[i]).eval()))
        displacement.values.push_back(c);
      if constexpr (Model::D == 2) {
        for (double c : {0.0, 0.0, static_cast<double>(p.w[i])}) spin.values.push_back(c);
      } else {
        for (double c : detail::padded(p.w[i])) spin.values.push_back(c);
      }
      // -1: an initial particle; otherwise the element it replaced.
      origin.values.push_back(static_cast<double>(m.particle_origin[i]));
    }
    for (auto* f : {&radius, &velocity, &displacement, &spin, &origin, &mass})
      g.add_point_field(std::move(*f));
    return g;
  }

  /// Contacts of the last step as lines: particle pair centre to centre, particle–block from
  /// the particle centre to the contact point. Cell data: normal force (positive in
  /// compression), shear force magnitude, bonded flag, kind (0 pair, 1 particle–block).
  template <class Model>
  static vtk::unstructured_grid contact_grid(const Model& m) {
    constexpr int D = Model::D;
    using law = typename Model::contact_law_type;
    const auto& contacts = m.contacts();
    const auto& forces = m.contact_forces();
    const auto& history = m.history();
    vtk::unstructured_grid g;
    vtk::field fn{"normal_force", 1, {}}, fs{"shear_force", 1, {}}, bonded{"bonded", 1, {}};
    vtk::field kind{"kind", 1, {}};
    index next = 0;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const auto& c = contacts[i];
      g.add_point(m.particles.x[c.key.a]);
      if (c.key.kind == contact_kind::particle_particle) {
        g.add_point(m.particles.x[c.key.b]);
      } else {
        g.add_point(c.point);
      }
      g.add_cell(vtk::cell_type::line, std::array<index, 2>{next, next + 1});
      next += 2;
      const bool have_force = i < forces.size();
      const vec<D> f = have_force ? forces[i].force : vec<D>::Zero();
      const double normal = have_force ? forces[i].normal : 0.0;
      fn.values.push_back(normal);
      fs.values.push_back((f - f.dot(c.normal) * c.normal).norm());
      bool intact = false;
      if constexpr (requires(const typename Model::state& s) { law::template intact<D>(s); })
        if (const auto* s = history.find(c.key)) intact = law::template intact<D>(*s);
      bonded.values.push_back(intact ? 1.0 : 0.0);
      kind.values.push_back(c.key.kind == contact_kind::particle_particle ? 0.0 : 1.0);
    }
    for (auto* f : {&fn, &fs, &bonded, &kind}) g.add_cell_field(std::move(*f));
    return g;
  }

 private:
  std::filesystem::path dir_;
  std::string prefix_;
  bool contacts_;
  vtk::precision precision_;
  vtk::pvd_series series_;
  std::size_t frames_ = 0;
  std::vector<double> times_;
};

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
  /// Reads every contact state of `m` now.
  template <class Model>
  void update(const Model& m) {
    refresh_ = nullptr;
    constexpr int D = Model::D;
    using law = typename Model::contact_law_type;
    intact_now_.clear();
    if constexpr (requires(const typename Model::state& s) { law::template intact<D>(s); }) {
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

/// CSV history of chosen block nodes: time, then per node its position, displacement and
/// velocity (D components each), in columns named `<label>_x`, `<label>_ux`, `<label>_vx`, ...
class point_monitor {
 public:
  point_monitor(const std::filesystem::path& path, std::vector<index> nodes,
                std::vector<std::string> labels, int dim)
      : nodes_(std::move(nodes)), csv_(path, columns(labels, dim, nodes_.size())), dim_(dim) {}
  /// Continues the history in `path` from its first `keep` bytes (csv_writer's resume).
  point_monitor(const std::filesystem::path& path, std::vector<index> nodes,
                std::vector<std::string> labels, int dim, std::uintmax_t keep)
      : nodes_(std::move(nodes)),
        csv_(path, columns(labels, dim, nodes_.size()), keep),
        dim_(dim) {}
  const csv_writer& csv() const { return csv_; }

  template <class Model>
  void operator()(const Model& m) {
    std::vector<double> row{m.time};
    for (index n : nodes_) {
      require(n >= 0 && n < m.blocks.nodes.size(), "point_monitor: node ", n, " does not exist (",
              m.blocks.nodes.size(), " block nodes)");
      const auto& x = m.blocks.nodes.x[n];
      for (int k = 0; k < dim_; ++k) row.push_back(x[k]);
      for (int k = 0; k < dim_; ++k) row.push_back(x[k] - m.blocks.nodes.x0[n][k]);
      for (int k = 0; k < dim_; ++k) row.push_back(m.blocks.nodes.v[n][k]);
    }
    csv_.row(row);
  }

 private:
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
  std::vector<index> nodes_;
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
