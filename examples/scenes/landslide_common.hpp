#pragma once
// What the landslide examples (rsa_slope, bedding_slope, gmsh_slope) share: their options (parsed
// by landslide_cli.hpp), meshes of mapped quadrilaterals / hexahedra, and the run loop with
// frames, monitors, progress, checkpoints and restart (examples/common/restart.hpp) and the
// closing line `max_displacement=<m> particles=<n> blocks=<n> time=<s>`. Started by mpirun on
// several ranks (built with bpcm::mpi), the run loop steps the model decomposed among them
// (mpi/distributed_model.hpp), with the results, frames and monitors of one rank.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/parallel.hpp"
#include "bpcm/io/checkpoint.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"
#include "bpcm/observe/every.hpp"
#include "bpcm/observe/frames.hpp"
#include "bpcm/observe/monitors.hpp"
#include "bpcm/observe/progress.hpp"
#include "bpcm/solve/model.hpp"
#if defined(BPCM_HAS_MPI)
#include "bpcm/mpi/distributed_model.hpp"
#endif
// Relative: the tests include this header too, without the examples' include path. The
// command line (CLI11) is in landslide_cli.hpp, for the two programs alone.
#include "../common/restart.hpp"

// Where scripts/plot_frames.py lives (the examples' CMakeLists define it).
#ifndef BPCM_SCRIPTS_DIR
#define BPCM_SCRIPTS_DIR "scripts"
#endif

namespace landslide {

/// The model of a rock slope that breaks (the bedding slope, a Gmsh slope): strain-softening
/// Mohr–Coulomb blocks (Eqs. 12–14), brittle Mohr–Coulomb contacts (Eqs. 15–21), a failed
/// element replaced by a random cluster (Eqs. 22–23).
template <int D>
struct breaking_rock_config {
  static constexpr int dim = D;
  using element = std::conditional_t<D == 2, bpcm::tri3, bpcm::tet4>;
  using block_law = bpcm::mohr_coulomb_softening;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::random_cluster;
};

/// Dissipation of the landslide examples (docs/examples/rsa_slope.md, "Dissipation"), the same in
/// both. Contacts: a normal coefficient of restitution, the quantity rockfall impact tests
/// measure; drop tests of boulders find it falling with the stiffness of the impacted material,
/// from rock to soil (Chau, Wong & Wu, Int. J. Rock Mech. Min. Sci. 39:69–77, 2002; Wong, Ho &
/// Chau, slope-material effects on the coefficient of restitution, ISRM), within the e ≈ 0.2–0.6
/// of rock and soil impacts. The values are picked in that range, not fitted to a run-out.
inline constexpr double rock_restitution = 0.5;  ///< rock on rock, rock on the bed
inline constexpr double soil_restitution = 0.3;  ///< any contact of a soil particle
/// Block elements: stiffness-proportional viscosity with the damping ratio ξ at an element's
/// highest frequency (block/element_damping.hpp, Munjiza 2004 §5.5). Numerical, not a rock
/// property: it removes the element-scale stress noise that failed elements of the bedding slab
/// on the uniform plane (docs/coupling.md, "Element damping"), and leaves the body's low modes
/// with ξ ω Δt_e/2, a few per cent.
inline constexpr double element_damping_ratio = 0.5;

namespace fs = std::filesystem;

struct options {
  std::string scale = "small";
  std::optional<double> time;  ///< simulated seconds (default: per scale)
  fs::path out;
  int frames = 20;
  int threads = 1;  ///< OpenMP threads (1: the 2-core machines these run on are shared)
  int dim = 2;
  bool plots = true;
  examples::restart_options restart;  ///< --checkpoint-every, --restart
  /// Smallest generated radius over the failed element's inscribed radius (random_cluster's
  /// min_radius_ratio; 0: the count of Eq. 22 as given).
  double min_radius_ratio = 0.0;
  bool scale_given = false, dim_given = false;  ///< set on the command line (not defaults)
  bool min_radius_ratio_given = false;
  /// Block-node substeps per particle step (model_settings::node_substeps): 0 chooses them from
  /// the two rates' limits where that pays, 1 is one rate for everything.
  int node_substeps = 0;
  bool node_substeps_given = false;
};

/// A structured mesh of the convex quadrilateral c0 c1 c2 c3 (counter-clockwise), nx × ny
/// cells of two triangles, by the bilinear map of the unit square.
inline bpcm::simplex_mesh<2> quad_mesh(const std::array<bpcm::vec<2>, 4>& c, int nx, int ny) {
  auto m = bpcm::structured_rectangle(bpcm::vec<2>(0, 0), bpcm::vec<2>(1, 1), nx, ny);
  for (auto& p : m.nodes) {
    const double s = p.x(), t = p.y();
    p = (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
  }
  return m;
}

/// The 2D quadrilateral extruded over z ∈ [z0, z1]: a structured tet4 mesh.
inline bpcm::simplex_mesh<3> extruded_quad_mesh(const std::array<bpcm::vec<2>, 4>& c, double z0,
                                                double z1, int nx, int ny, int nz) {
  auto m = bpcm::structured_box(bpcm::vec<3>(0, 0, 0), bpcm::vec<3>(1, 1, 1), nx, ny, nz);
  for (auto& p : m.nodes) {
    const double s = p.x(), t = p.y(), w = p.z();
    const bpcm::vec<2> q =
        (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
    p = bpcm::vec<3>(q.x(), q.y(), z0 + w * (z1 - z0));
  }
  return m;
}

/// Largest displacement of any block node of a free body or any particle.
template <class Model>
double max_displacement(const Model& m, bpcm::index first_free_node = 0) {
  double d = 0.0;
  for (bpcm::index i = first_free_node; i < m.blocks.nodes.size(); ++i)
    d = std::max(d, (m.blocks.nodes.x[i] - m.blocks.nodes.x0[i]).norm());
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    d = std::max(d, (m.particles.x[i] - m.particle_x0[i]).norm());
  return d;
}

/// Throws if any position or velocity is not finite (a blown-up run must not pass as a result).
template <class Model>
void require_finite(const Model& m) {
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i)
    bpcm::require(m.blocks.nodes.x[i].allFinite() && m.blocks.nodes.v[i].allFinite(), "block node ",
                  i, " has a non-finite position or velocity at t = ", m.time);
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    bpcm::require(m.particles.x[i].allFinite() && m.particles.v[i].allFinite(), "particle ", i,
                  " has a non-finite position or velocity at t = ", m.time);
}

/// Out of line: inlined into the stepping loop, GCC 12 reports a false -Wrestrict in the string
/// concatenation of progress::update.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
[[gnu::noinline]] inline void report(bpcm::progress& bar, double time, double end, long long steps,
                                     long long particles) {
  bar.update(time, end, steps, particles);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

/// A monitor: block node `node`, or with `particle` set, the particle of that index.
struct monitor_point {
  std::string label;
  bpcm::index node;
  bool particle = false;
};

/// An observer that prints the time-step report (model::last_step_report) when the multi-rate
/// split changes, or when another class of entity comes to set the step and the step moved by
/// more than a tenth since the report last printed (a step that only changes hands between
/// particle and particle–block contacts of about equal limits is not news).
struct step_class_watch {
  bpcm::step_class last;
  int last_substeps = 1;
  double last_step = 0.0;
  long long seen = -1;
  /// It reads the clock and the step report alone (solve/observer.hpp): a decomposed run calls it
  /// with rank 0's part, without a gather.
  static constexpr bool whole_model = false;
  template <class Model>
  void operator()(const Model& m) {
    if (m.step_estimates() == seen) return;
    seen = m.step_estimates();
    const bpcm::time_step_report& r = m.last_step_report();
    const bool moved = !(std::abs(r.time_step - last_step) <= 0.1 * last_step);
    if (r.substeps == last_substeps && (r.governing == last || !moved)) return;
    last = r.governing;
    last_substeps = r.substeps;
    last_step = r.time_step;
    std::printf("t=%.6g s: %s", m.time, r.to_string().c_str());
  }
};

/// The progress line, an observer on one rank; a decomposed run draws it from its counts after
/// every step (show), without gathering the model.
struct progress_line {
  bpcm::progress& bar;
  double end;
  template <class Model>
  void operator()(const Model& s) {
    show(s.time, s.step_count, static_cast<long long>(s.particles.size()));
  }
  void show(double time, long long steps, long long particles) {
    report(bar, time, end, steps, particles);
  }
};

/// The run of `m`, with its observers, by `step_to(t_end, progress, observers...)`:
/// m.run_until on one rank; a decomposed run that leaves the whole model in `m` afterwards
/// (run() below). `ranks` is what the throughput line reports.
template <class Model, class StepTo>
std::pair<double, double> observed_run(Model& m, StepTo&& step_to, int ranks,
                                       const std::string& name, const options& o, double t_end,
                                       double monitor_interval,
                                       const std::vector<monitor_point>& points,
                                       const std::optional<bpcm::checkpoint_extras>& resumed) {
  fs::create_directories(o.out);
  bpcm::model_frames frames(o.out, name);
  bpcm::bond_tracker bonds;
  std::vector<bpcm::monitor_target> targets;
  std::vector<std::string> labels;
  for (const auto& p : points) {
    targets.push_back(p.particle ? bpcm::monitor_target::particle(p.node)
                                 : bpcm::monitor_target::node(p.node));
    labels.push_back(p.label);
  }
  const fs::path globals_csv = o.out / "globals.csv", points_csv = o.out / "points.csv";
  bpcm::global_monitor globals =
      resumed
          ? bpcm::global_monitor(globals_csv, &bonds, resumed->get<std::uint64_t>("globals_bytes"))
          : bpcm::global_monitor(globals_csv, &bonds);
  bpcm::point_monitor monitor = bpcm::point_monitor::following(
      points_csv, targets, labels, Model::D,
      resumed ? std::optional<std::uintmax_t>(resumed->get<std::uint64_t>("points_bytes"))
              : std::nullopt);
  const double frame_interval = t_end / o.frames;
  double mass0 = 0.0, frame_start = frame_interval, monitor_start = monitor_interval;
  if (resumed) {
    frames.resume(resumed->get_all<double>("frame_times"));
    bonds.resume(resumed->get_all<bpcm::contact_key>("bonds_ever"));
    mass0 = resumed->get<double>("mass_initial");
    frame_start = examples::next_sample(m, frame_interval, frame_interval);
    monitor_start = examples::next_sample(m, monitor_interval, monitor_interval);
    bonds(m);
  } else {
    bonds(m);
    mass0 = m.total_mass();
    frames(m);
    globals(m);
    monitor(m);
  }
  auto cursors = [&](bpcm::checkpoint_extras& x) {
    x.put("frame_times", frames.times());
    x.put("bonds_ever", bonds.ever());
    x.put("mass_initial", mass0);
    x.put("scale", o.scale);  // the scene, for a restart (landslide_cli.hpp)
    x.put("dim", o.dim);
    x.put("globals_bytes", static_cast<std::uint64_t>(globals.csv().bytes()));
    x.put("points_bytes", static_cast<std::uint64_t>(monitor.csv().bytes()));
  };
  bpcm::progress bar(name);
  // The time-step report at the start, and again when the split or the governing class changes
  // (step_class_watch).
  const bpcm::time_step_report start = m.step_report();
  std::printf("%s", start.to_string().c_str());
  step_class_watch watch{start.governing, start.substeps, start.time_step};
  // The checkpoint observer comes last: it saves the cursors of this step's outputs.
  const long long steps0 = m.step_count, broad0 = m.particle_broad_phase_runs();
  const double time0 = m.time;
  const auto wall0 = std::chrono::steady_clock::now();
  progress_line progress{bar, t_end};
  step_to(t_end, &progress, bonds, bpcm::every(frame_interval, frames, frame_start),
          bpcm::every(monitor_interval, globals, monitor_start),
          bpcm::every(monitor_interval, monitor, monitor_start), watch,
          examples::checkpoints(o.restart, o.out, name, cursors));
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall0;
  // The bond count of the closing lines reads the model as it ends (a decomposed run's
  // observers saw it last at their last sample).
  bonds(m);
  bar.finish(m.time, t_end, m.step_count, static_cast<long long>(m.particles.size()));
  require_finite(m);
  const double mass1 = m.total_mass();
  if (o.plots) {
    const std::string command = std::string("/usr/bin/python3 \"") + BPCM_SCRIPTS_DIR +
                                "/plot_frames.py\" \"" + o.out.string() + "\" --prefix " + name +
                                " >/dev/null";
    if (std::system(command.c_str()) != 0)
      std::fprintf(stderr, "%s: the PNGs were not made (needs /usr/bin/python3 with matplotlib)\n",
                   name.c_str());
  }
  // Throughput of the stepping loop alone (frames and monitors included, settling and the
  // scene's construction not).
  const long long steps = m.step_count - steps0;
  const double per_wall = wall.count() > 0.0 ? 1.0 / wall.count() : 0.0;
  std::printf(
      "steps=%lld wall=%.3f s steps_per_s=%.4g time_step=%.4g s sim_per_wall=%.4g "
      "broad_phase_runs=%lld ranks=%d threads=%d\n",
      steps, wall.count(), static_cast<double>(steps) * per_wall, m.time_step(),
      (m.time - time0) * per_wall, m.particle_broad_phase_runs() - broad0, ranks,
      bpcm::parallel_threads());
  std::printf("frames=%zu pvd=%s\n", frames.frames(), frames.pvd().string().c_str());
  std::printf("mass_initial=%.17g mass_final=%.17g relative_mass_change=%.3g\n", mass0, mass1,
              std::abs(mass1 - mass0) / mass0);
  std::printf("replaced_elements=%zu broken_bonds=%zu\n", m.replacements.size(), bonds.broken());
  return {mass0, mass1};
}

#if defined(BPCM_HAS_MPI)
template <class Config>
bpcm::mpi::distributed_model<Config> decompose(bpcm::mpi::communicator world,
                                               const bpcm::model<Config>& m) {
  return bpcm::mpi::distributed_model<Config>(world, m);
}
#endif

/// model::settle(duration, alpha), decomposed like run() under mpirun on several ranks (every
/// rank has built the same whole model, and holds the settled whole model afterwards, bit for
/// bit what one rank settles).
template <class Model>
void settle(Model& m, double duration, double alpha) {
#if defined(BPCM_HAS_MPI)
  const bpcm::mpi::communicator world;
  if (world.size() > 1) {
    auto d = decompose(world, m);
    d.settle(duration, alpha);
    m = d.gather_model();
    return;
  }
#endif
  m.settle(duration, alpha);
}

/// Runs `m` to `t_end` writing `frames` frames (plus one at the start), the monitors
/// `points.csv` (monitor points) and `globals.csv` every `monitor_interval`, a progress line,
/// checkpoints (--checkpoint-every) and (if `plots`) the PNGs through scripts/plot_frames.py.
/// With `resumed` (the extras of the checkpoint `m` was restored from) the frame series, the
/// monitors and the bond count continue those of the run that wrote it. Returns the mass
/// before and after.
///
/// Under mpirun on several ranks (built with bpcm::mpi) every rank has built, restored and
/// settled the same whole model `m`; it is decomposed here (mpi::distributed_model), rank 0
/// observes the gathered model and writes every file and line, and at the end `m` is the
/// whole model again on every rank, bit for bit what one rank ends with.
template <class Model>
std::pair<double, double> run(Model& m, const std::string& name, const options& o, double t_end,
                              double monitor_interval, const std::vector<monitor_point>& points,
                              const std::optional<bpcm::checkpoint_extras>& resumed) {
  // The multi-rate split (docs/conventions.md "Multi-rate stepping"): chosen here, after the
  // settling, and kept by a checkpoint with the other settings.
  if (resumed) {
    bpcm::require(!o.node_substeps_given || m.settings.node_substeps == o.node_substeps, name,
                  ": --restart continues --node-substeps ", m.settings.node_substeps, ", not ",
                  o.node_substeps, " (leave it out, or start a new run)");
  } else {
    m.settings.node_substeps = o.node_substeps;
    m.use_stable_time_step();
  }
#if defined(BPCM_HAS_MPI)
  const bpcm::mpi::communicator world;
  if (world.size() > 1) {
    auto d = decompose(world, m);
    // Every rank makes the same collective calls; the observers are rank 0's (model::run_until's
    // loop, with the progress drawn from the counts every rank holds).
    const auto step_to = [&](double t, progress_line* progress, auto&&... observers) {
      while (d.time() < t - 0.5 * d.time_step()) {
        d.step_with(d.local().blocks.damping, observers...);
        if (progress) progress->show(d.time(), d.step_count(), d.global_count());
      }
      m = d.gather_model();
    };
    if (world.rank() != 0) {
      step_to(t_end, nullptr);
      return {0.0, 0.0};
    }
    return observed_run(m, step_to, world.size(), name, o, t_end, monitor_interval, points,
                        resumed);
  }
#endif
  const auto step_to = [&m](double t, progress_line* progress, auto&&... observers) {
    m.run_until(t, *progress, observers...);
  };
  return observed_run(m, step_to, 1, name, o, t_end, monitor_interval, points, resumed);
}

/// The closing line of both examples; `blocks` is what the example counts as a block (rock
/// bodies in rsa_slope, live elements of the slide body in bedding_slope).
template <class Model>
void print_last_line(const Model& m, bpcm::index first_free_node, long long blocks) {
  std::printf("max_displacement=%.6g particles=%lld blocks=%lld time=%.4g\n",
              max_displacement(m, first_free_node), static_cast<long long>(m.particles.size()),
              blocks, m.time);
}

}  // namespace landslide
