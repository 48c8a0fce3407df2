#pragma once
/// \file
/// ParaView frames of a whole `bpcm::model<Config>` while it runs: blocks, particles and
/// (optionally) contacts tied together by one `.pvd` per run. `model_frames` is an observer for
/// `model::run_until(t, observers...)`, one frame per call; `every(interval, frames)`
/// (observe/every.hpp) thins it to one frame per `interval` of simulated time:
///
///     bpcm::model_frames frames(out, "rsa_slope");
///     m.run_until(600.0, bpcm::every(6.0, frames));
///
/// Field layout (ParaView conventions): vectors have three components (z = 0 in 2D); the stress
/// is a symmetric tensor in ParaView's order xx, yy, zz, xy, yz, xz (the library's Voigt order
/// is xx, yy, zz, yz, zx, xy, core/voigt.hpp), tension positive. Deleted elements stay in the
/// block frames with alive = 0 so that cell ids do not move between frames (use a Threshold on
/// `alive` in ParaView, as scripts/plot_frames.py does).

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/vtk.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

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
    constexpr bool plastic = block_law_traits<law>::plastic_strain;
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
      if constexpr (contact_law_traits<law, D>::bondable)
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

}  // namespace bpcm
