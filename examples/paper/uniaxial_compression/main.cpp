// Uniaxial compression of a rock sample between rigid frictionless platens (seed paper Fig. 8).
// See docs/examples/uniaxial_compression.md for the set-up, the results and how to read them.
//
//   uniaxial_compression [--dim 2|3] [--cohesion 3e6] [--tension 1e6] [--friction-deg 45]
//                        [--dilation-deg 10] [--youngs 30e9] [--poisson 0.25]
//                        [--elements 7580] [--csv FILE] [--vtk DIR] [--plot FILE.png] [--out DIR]
//                        [--platens smooth|rough] [--replace single|cluster|none] [--seed 1]
//                        [--max-strain-factor 3] [--tension-softening tensile|bulk]
//                        [--checkpoint-every SECONDS] [--restart FILE]
//
// Runs on bpcm::model<Config>: past the peak, elements whose strength has softened to zero are
// replaced by one particle each (single, the default and the paper's choice), by a seeded random
// cluster (cluster), or stay in the mesh (none). Prints progress, writes the CSV
// `axial_strain,axial_stress` (compression positive) and ends with the line `peak_stress=<Pa>`.
// With --out DIR it also writes DIR/final_elements.csv and DIR/final_particles.csv, the state at
// the end (plot_failure.py draws them). --checkpoint-every writes
// <--out or .>/uniaxial_compression_checkpoint_<step>.bpcm every SECONDS of simulated time;
// --restart FILE (same options otherwise) continues one to the end of the test, the curve CSV
// and the VTK series continued, with the same closing line as the run that never stopped.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/io/csv.hpp"
#include "bpcm/io/vtk.hpp"
#include "cli.hpp"
#include "restart.hpp"
#include "scenes/uniaxial_model.hpp"

namespace {

namespace fs = std::filesystem;

struct command_line {
  uniaxial::options run;
  uniaxial::model_options model;
  bool elements_given = false;
  std::optional<fs::path> csv, vtk, plot, out;
  examples::restart_options restart;  ///< --checkpoint-every, --restart
};

command_line parse(int argc, char** argv) {
  command_line c;
  examples::command_line cli(
      "uniaxial_compression",
      "uniaxial_compression [--dim 2|3] [--cohesion 3e6] [--tension 1e6] [--friction-deg 45]"
      " [--dilation-deg 10] [--youngs 30e9] [--poisson 0.25] [--elements 7580] [--csv FILE]"
      " [--vtk DIR] [--plot FILE.png] [--out DIR] [--platens smooth|rough]"
      " [--replace single|cluster|none] [--seed 1] [--max-strain-factor 3]"
      " [--tension-softening tensile|bulk]");
  const std::pair<const char*, double*> numbers[] = {
      {"--cohesion", &c.run.cohesion},
      {"--tension", &c.run.tension},
      {"--friction-deg", &c.run.friction_deg},
      {"--dilation-deg", &c.run.dilation_deg},
      {"--youngs", &c.run.youngs},
      {"--poisson", &c.run.poisson},
      {"--max-strain-factor", &c.run.max_strain_factor}};
  for (const auto& n : numbers) {
    const char* name = n.first;
    double* target = n.second;
    cli.option(name, [&cli, name, target](const std::string& v) { *target = cli.number(name, v); });
  }
  const std::pair<const char*, std::optional<fs::path>*> paths[] = {
      {"--csv", &c.csv}, {"--vtk", &c.vtk}, {"--plot", &c.plot}, {"--out", &c.out}};
  for (const auto& p : paths) {
    std::optional<fs::path>* target = p.second;
    cli.option(p.first, [target](const std::string& v) { *target = fs::path(v); });
  }
  cli.option("--dim", [&](const std::string& v) {
    c.run.dim = static_cast<int>(cli.integer("--dim", v, 2, 3));
  });
  cli.option("--platens", [&](const std::string& v) {
    c.run.rough_platens = cli.choice("--platens", v, {"smooth", "rough"}) == "rough";
  });
  cli.option("--tension-softening", [&](const std::string& v) {
    using measure = bpcm::mohr_coulomb_softening::tension_softening;
    c.run.tension_measure = cli.choice("--tension-softening", v, {"tensile", "bulk"}) == "bulk"
                                ? measure::bulk_plastic_strain
                                : measure::tensile_plastic_strain;
  });
  cli.option("--replace",
             [&](const std::string& v) { c.model.replace = uniaxial::replacement_from(v); });
  cli.option("--seed", [&](const std::string& v) {
    c.model.seed = static_cast<std::uint64_t>(cli.integer("--seed", v, 0, 1LL << 53));
  });
  cli.option("--elements", [&](const std::string& v) {
    c.run.elements = static_cast<int>(cli.integer("--elements", v, 1, 100000000));
    c.elements_given = true;
  });
  c.restart.add_to(cli);
  cli.parse(argc, argv);
  // 3D is coarser by default: 6 × 6 × 12 hexahedra of 6 tetrahedra = 2592 tet4.
  if (c.run.dim == 3 && !c.elements_given) c.run.elements = 2592;
  if (c.out) {
    if (!c.csv) c.csv = *c.out / "stress_strain.csv";
    if (!c.vtk) c.vtk = *c.out / "vtk";
  }
  if (!c.csv) c.csv = fs::path("uniaxial_compression.csv");
  return c;
}

/// One VTK frame of the elements with their plastic state, and the nodal displacement.
template <class System>
void write_frame(const System& sys, const fs::path& file) {
  bpcm::vtk::unstructured_grid g;
  for (const auto& x : sys.nodes.x) g.add_point(x);
  using E = typename System::element_type;
  const auto type = E::dim == 2 ? bpcm::vtk::cell_type::triangle : bpcm::vtk::cell_type::tetra;
  std::vector<double> ks, kt, c, t, failed, alive;
  std::vector<Eigen::Matrix<double, 6, 1>> stress;
  for (bpcm::index e = 0; e < sys.elements.size(); ++e) {
    g.add_cell(type, sys.elements.nodes[e]);
    const auto& s = sys.elements.state[e];
    ks.push_back(s.kappa_s);
    kt.push_back(s.kappa_t);
    c.push_back(sys.cohesion(e));
    t.push_back(sys.tensile_strength(e));
    failed.push_back(s.flags);
    stress.push_back(sys.elements.stress[e]);
  }
  std::vector<Eigen::Matrix<double, System::dim, 1>> u;
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i) u.push_back(sys.nodes.x[i] - sys.nodes.x0[i]);
  using grid = bpcm::vtk::unstructured_grid;
  g.add_point_field(grid::make_field("displacement", u));
  g.add_cell_field(grid::make_field("shear_plastic_strain", ks));
  g.add_cell_field(grid::make_field("tensile_plastic_strain", kt));
  g.add_cell_field(grid::make_field("cohesion", c));
  g.add_cell_field(grid::make_field("tensile_strength", t));
  g.add_cell_field(grid::make_field("failure_flags", failed));
  g.add_cell_field(grid::make_field("stress", stress));
  g.write(file);
}

/// The first interpreter that can import matplotlib, or empty.
std::string python_with_matplotlib() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("BPCM_PYTHON")) candidates.emplace_back(env);
  candidates.emplace_back("/usr/bin/python3");
  candidates.emplace_back("python3");
  for (const auto& p : candidates) {
    const std::string probe = "\"" + p + "\" -c \"import matplotlib\" >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return p;
  }
  return {};
}

/// The state at the end: each live element's nodes and plastic state, each particle.
template <class Model>
void write_final_state(const Model& m, const fs::path& dir) {
  constexpr int D = Model::D;
  std::vector<std::string> ecols;
  for (int k = 0; k <= D; ++k)
    for (int j = 0; j < D; ++j) {
      char name[16];
      std::snprintf(name, sizeof name, "x%d_%c", k, "xyz"[j]);
      ecols.emplace_back(name);
    }
  ecols.insert(ecols.end(), {"shear_plastic_strain", "tensile_plastic_strain"});
  bpcm::csv_writer elements(dir / "final_elements.csv", ecols);
  const auto& b = m.blocks;
  for (bpcm::index e = 0; e < b.elements.size(); ++e) {
    if (!b.elements.alive[e]) continue;
    std::vector<double> row;
    for (bpcm::index n : b.elements.nodes[e])
      for (int j = 0; j < D; ++j) row.push_back(b.nodes.x[n][j]);
    row.push_back(b.elements.state[e].kappa_s);
    row.push_back(b.elements.state[e].kappa_t);
    elements.row(row);
  }
  std::vector<std::string> pcols;
  for (int j = 0; j < D; ++j) pcols.emplace_back(1, "xyz"[j]);
  pcols.insert(pcols.end(), {"radius", "origin_element"});
  bpcm::csv_writer particles(dir / "final_particles.csv", pcols);
  for (bpcm::index i = 0; i < m.particles.size(); ++i) {
    std::vector<double> row;
    for (int j = 0; j < D; ++j) row.push_back(m.particles.x[i][j]);
    row.push_back(m.particles.r[i]);
    row.push_back(static_cast<double>(m.particle_origin[i]));
    particles.row(row);
  }
}

template <int D, class Generation>
int run(const command_line& c) {
  const uniaxial::options& o = c.run;
  const char* mode = c.model.replace == uniaxial::replacement_mode::single    ? "single particle"
                     : c.model.replace == uniaxial::replacement_mode::cluster ? "random cluster"
                                                                              : "none";
  std::printf(
      "uniaxial_compression: %dD, E = %g Pa, nu = %g, c = %g Pa, sigma_t = %g Pa, "
      "phi = %g deg, psi = %g deg, %s platens, replacement: %s, sigma_t softened by the %s "
      "plastic strain\n",
      D, o.youngs, o.poisson, o.cohesion, o.tension, o.friction_deg, o.dilation_deg,
      o.rough_platens ? "rough" : "frictionless", mode,
      o.tension_measure == bpcm::mohr_coulomb_softening::tension_softening::bulk_plastic_strain
          ? "bulk"
          : "tensile");
  (void)uniaxial::material(o);  // validates the material before any output file is created
  const std::vector<std::string> columns{"axial_strain", "axial_stress"};
  std::optional<bpcm::csv_writer> csv;  // a restart continues the curve instead (below)
  if (!c.restart.restarting()) csv.emplace(*c.csv, columns);
  std::optional<bpcm::vtk::pvd_series> series;
  if (c.vtk) series.emplace(*c.vtk / "uniaxial_compression.pvd");
  auto frame_file = [&](std::size_t i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.vtu", i);
    return *c.vtk / name;
  };
  const int frame_every = 20;  // samples between VTK frames
  int sample = 0;
  std::vector<double> frame_times;
  double peak_so_far = 0.0;
  const double analytic = uniaxial::analytical_ucs(o);
  auto observe = [&](const auto& m, double strain, double stress, bool last) {
    csv->row({strain, stress});
    peak_so_far = std::max(peak_so_far, stress);
    if (sample % 40 == 0 || last) {
      int failed = 0;
      for (const auto& s : m.blocks.elements.state)
        failed += (s.flags & uniaxial::law::shear_past) ? 1 : 0;
      std::printf(
          "  strain %.4e  stress %.4e Pa  (peak so far %.4e, analytic %.4e)  "
          "%d elements yielded in shear, %zu replaced, %d particles\n",
          strain, stress, peak_so_far, analytic, failed, m.replacements.size(),
          static_cast<int>(m.particles.size()));
      std::fflush(stdout);
    }
    if (series && (sample % frame_every == 0 || last)) {
      const fs::path file = frame_file(frame_times.size());
      write_frame(m.blocks, file);
      series->add(m.time, file);
      frame_times.push_back(m.time);
    }
    ++sample;
  };
  // --restart: the model, the loop's platen travel and sample cursor, the curve so far and the
  // outputs' cursors come back from the checkpoint (there is no --time: the run goes on to its
  // end as the one that wrote the checkpoint would have).
  auto restore = [&](auto& m, uniaxial::loop_state& state, uniaxial::result& r) {
    const auto x = examples::restore(m, c.restart, "uniaxial_compression",
                                     std::numeric_limits<double>::infinity());
    if (!x) return;
    state.displacement = x->template get<double>("displacement");
    state.next_sample = x->template get<double>("next_sample");
    r.steps = x->template get<long>("steps");
    r.strain = x->template get_all<double>("curve_strain");
    r.stress = x->template get_all<double>("curve_stress");
    r.peak_stress = x->template get<double>("peak_stress");
    r.peak_strain = x->template get<double>("peak_strain");
    sample = x->template get<int>("sample");
    peak_so_far = x->template get<double>("peak_so_far");
    frame_times = x->template get_all<double>("frame_times");
    if (series)
      for (std::size_t i = 0; i < frame_times.size(); ++i)
        series->add(frame_times[i], frame_file(i));
    csv.emplace(*c.csv, columns, x->template get<std::uint64_t>("csv_bytes"));
  };
  const uniaxial::loop_state* state_now = nullptr;
  const uniaxial::result* result_now = nullptr;
  auto checkpoint =
      examples::checkpoints(c.restart, c.out.value_or(fs::path(".")), "uniaxial_compression",
                            [&](bpcm::checkpoint_extras& x) {
                              x.put("displacement", state_now->displacement);
                              x.put("next_sample", state_now->next_sample);
                              x.put("steps", result_now->steps);
                              x.put("curve_strain", result_now->strain);
                              x.put("curve_stress", result_now->stress);
                              x.put("peak_stress", result_now->peak_stress);
                              x.put("peak_strain", result_now->peak_strain);
                              x.put("sample", sample);
                              x.put("peak_so_far", peak_so_far);
                              x.put("frame_times", frame_times);
                              x.put("csv_bytes", static_cast<std::uint64_t>(csv->bytes()));
                            });
  auto after_step = [&](const auto& m, const uniaxial::loop_state& state,
                        const uniaxial::result& r) {
    state_now = &state;
    result_now = &r;
    checkpoint(m);
  };
  uniaxial::model_for<D, Generation> m(c.model.seed, bpcm::local_damping(o.damping));
  const uniaxial::result r =
      uniaxial::run_model<D, Generation>(o, c.model, observe, &m, restore, after_step);
  std::printf("elements: %d %s, steps: %ld, first dt = %.4g s, last dt = %.4g s\n", r.elements,
              D == 2 ? "tri3" : "tet4", r.steps, r.dt, m.time_step());
  std::printf("replaced %zu elements by %d particles\n", m.replacements.size(),
              static_cast<int>(m.particles.size()));
  std::printf(
      "peak %.6g Pa at axial strain %.4g; analytical 2c tan(45 + phi/2) = %.6g Pa "
      "(difference %+.2f %%)\n",
      r.peak_stress, r.peak_strain, r.analytical_peak,
      100.0 * (r.peak_stress / r.analytical_peak - 1.0));
  std::printf("curve written to %s\n", c.csv->string().c_str());
  if (c.out) {
    write_final_state(m, *c.out);
    std::printf("final state written to %s/final_{elements,particles}.csv\n",
                c.out->string().c_str());
  }
  if (c.plot) {
    const std::string python = python_with_matplotlib();
    if (python.empty()) {
      std::fprintf(stderr, "uniaxial_compression: --plot skipped, no python3 with matplotlib\n");
    } else {
      const std::string cmd = "\"" + python +
                              "\" \"" BPCM_SCRIPTS_DIR "/plot_uniaxial.py\" curve \"" +
                              c.csv->string() + "\" \"" + c.plot->string() + "\" --ucs " +
                              std::to_string(r.analytical_peak) + " 1>&2";
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "uniaxial_compression: the plot script failed\n");
      else
        std::printf("plot written to %s\n", c.plot->string().c_str());
    }
  }
  std::printf("peak_stress=%.9g\n", r.peak_stress);
  return 0;
}

template <int D>
int run(const command_line& c) {
  if (c.model.replace == uniaxial::replacement_mode::cluster)
    return run<D, bpcm::random_cluster>(c);
  return run<D, bpcm::single_particle>(c);
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main([&] {
    const command_line c = parse(argc, argv);
    return c.run.dim == 2 ? run<2>(c) : run<3>(c);
  });
}
