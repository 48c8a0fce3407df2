// The sliding/rolling particle of the seed paper (Figs. 5–7): a particle released on a fixed
// 30° slope, with or without rotation, against the analytical solutions of docs/theory.md §3.1.
//
//   sliding_particle [--dim 2|3] [--slope-deg 30] [--friction-deg 20] [--rotation on|off]
//                    [--time 2.0] [--csv FILE] [--plot FILE.png] [--sweep] [--out DIR]
//
// Writes the CSV t,s,s_analytic,v,omega; the last line of stdout is s=<distance along the
// slope at the final time, metres>. --sweep runs φ = 0, 10, 20, 30, 40° with and without
// rotation and plots one PNG per mode (through scripts/plot_sliding.py when python3 with
// matplotlib is available; the CSVs are written either way).

#include <bpcm/core/error.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "scenes/sliding_case.hpp"

namespace {

struct cli {
  sliding::options run;
  std::string csv;
  std::string plot;
  std::string out = "out/sliding_particle";
  bool sweep = false;
};

cli parse(int argc, char** argv) {
  cli c;
  examples::command_line line("sliding_particle",
                              "sliding_particle [--dim 2|3] [--slope-deg 30] [--friction-deg 20]"
                              " [--rotation on|off] [--time 2.0] [--csv FILE] [--plot FILE.png]"
                              " [--sweep] [--out DIR]");
  line.option("--dim", [&](const std::string& v) {
    c.run.dim = static_cast<int>(line.integer("--dim", v, 2, 3));
  });
  line.option("--slope-deg", [&](const std::string& v) {
    c.run.slope_deg = line.number("--slope-deg", v);
    bpcm::require(c.run.slope_deg > 0.0 && c.run.slope_deg < 90.0,
                  "sliding_particle: --slope-deg must be in (0, 90), got ", c.run.slope_deg);
  });
  line.option("--friction-deg", [&](const std::string& v) {
    c.run.friction_deg = line.number("--friction-deg", v);
    bpcm::require(c.run.friction_deg >= 0.0 && c.run.friction_deg < 90.0,
                  "sliding_particle: --friction-deg must be in [0, 90), got ", c.run.friction_deg);
  });
  line.option("--rotation", [&](const std::string& v) {
    c.run.rotation = line.choice("--rotation", v, {"on", "off"}) == "on";
  });
  line.option("--time", [&](const std::string& v) {
    c.run.duration = line.number("--time", v);
    bpcm::require(c.run.duration > 0.0 && c.run.duration <= 100.0,
                  "sliding_particle: --time must be in (0, 100] s, got ", c.run.duration);
  });
  line.option("--csv", [&](const std::string& v) { c.csv = v; });
  line.option("--plot", [&](const std::string& v) { c.plot = v; });
  line.option("--out", [&](const std::string& v) { c.out = v; });
  line.flag("--sweep", [&] { c.sweep = true; });
  line.parse(argc, argv);
  return c;
}

sliding::result simulate(const sliding::options& o, bool verbose) {
  double next = 0.0;
  auto progress = [&](double t) {
    if (!verbose || t + 1e-9 < next) return;
    next += o.duration / 10.0;
    std::cout << "  t = " << t << " s\n";
  };
  return o.dim == 2 ? sliding::run<2>(o, progress) : sliding::run<3>(o, progress);
}

void write_csv(const std::string& path, const sliding::result& r) {
  std::ofstream f(path);
  bpcm::require(static_cast<bool>(f), "cannot write the CSV file '", path, "'");
  f.precision(10);
  f << "t,s,s_analytic,v,omega\n";
  for (const auto& s : r.samples)
    f << s.t << ',' << s.s << ',' << s.s_analytic << ',' << s.v << ',' << s.omega << '\n';
  bpcm::require(static_cast<bool>(f), "writing the CSV file '", path, "' failed");
}

std::string quoted(const std::string& s) {
  bpcm::require(s.find('\'') == std::string::npos, "path with a quote is not supported: ", s);
  std::ostringstream q;
  q << '\'' << s << '\'';
  return q.str();
}

/// Plots the given CSVs into `png` with scripts/plot_sliding.py; returns false when no python3
/// with matplotlib is available (the run itself does not depend on it). The python3 on PATH is
/// tried first, then the system one (a user-level python may lack the Debian matplotlib).
bool plot(const std::string& png, const std::string& title,
          const std::vector<std::pair<std::string, std::string>>& curves) {
  std::ostringstream args;
  args << quoted(BPCM_PLOT_SCRIPT) << ' ' << quoted(png) << ' ' << quoted(title);
  for (const auto& [label, csv] : curves) args << ' ' << quoted(label) << ' ' << quoted(csv);
  args << " > /dev/null 2>&1";
  for (const char* python : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(python) + " " + args.str();
    if (std::system(cmd.c_str()) == 0) return true;
  }
  return false;
}

std::string phi_label(double phi) {
  std::ostringstream s;
  s << "φ = " << phi << "°";
  return s.str();
}

std::string mode_name(bool rotation) {
  return rotation ? "rotation" : "no_rotation";
}

std::string tag(const sliding::options& o) {
  std::ostringstream s;
  s << o.dim << "d_" << mode_name(o.rotation) << "_phi" << o.friction_deg;
  return s.str();
}

void report(const sliding::options& o, const sliding::result& r) {
  std::printf("  dim %d  slope %g°  friction %g°  rotation %s  dt %.3g s  steps %ld\n", o.dim,
              o.slope_deg, o.friction_deg, o.rotation ? "on" : "off", r.dt, r.steps);
  std::vector<double> times;
  for (double t : {1.0, 2.0, o.duration})
    if (t <= o.duration + 1e-9 && (times.empty() || std::abs(times.back() - t) > 1e-9))
      times.push_back(t);
  for (double t : times) {
    const auto& s = sliding::at(r, t);
    const double err =
        s.s_analytic > 0.0 ? std::abs(s.s - s.s_analytic) / s.s_analytic : std::abs(s.s);
    std::printf("    t = %.4f s  s = %.6f m  s_analytic = %.6f m  %s = %.3e\n", s.t, s.s,
                s.s_analytic, s.s_analytic > 0.0 ? "rel. error" : "|s| (m)", err);
  }
}

int run(int argc, char** argv) {
  const cli c = parse(argc, argv);
  std::filesystem::create_directories(c.out);
  const std::filesystem::path out(c.out);
  double final_s = 0.0;
  if (!c.sweep) {
    std::cout << "sliding_particle: " << tag(c.run) << "\n";
    const auto r = simulate(c.run, true);
    report(c.run, r);
    const std::string csv =
        c.csv.empty() ? (out / ("sliding_" + tag(c.run) + ".csv")).string() : c.csv;
    write_csv(csv, r);
    std::cout << "  CSV: " << csv << "\n";
    if (!c.plot.empty()) {
      if (plot(c.plot, "sliding particle " + tag(c.run), {{phi_label(c.run.friction_deg), csv}}))
        std::cout << "  plot: " << c.plot << "\n";
      else
        std::cout << "  plot skipped (python3 with matplotlib not available)\n";
    }
    final_s = r.samples.back().s;
  } else {
    bool requested_done = false;
    std::ofstream table(out / "sweep_errors.csv");
    table << "dim,rotation,friction_deg,t,s,s_analytic,rel_error\n";
    for (bool rotation : {false, true}) {
      std::vector<std::pair<std::string, std::string>> curves;
      for (double phi : {0.0, 10.0, 20.0, 30.0, 40.0}) {
        sliding::options o = c.run;
        o.rotation = rotation;
        o.friction_deg = phi;
        std::cout << "sliding_particle: " << tag(o) << "\n";
        const auto r = simulate(o, false);
        report(o, r);
        const std::string csv = (out / ("sweep_" + tag(o) + ".csv")).string();
        write_csv(csv, r);
        curves.emplace_back(phi_label(phi), csv);
        for (double t : {1.0, 2.0}) {
          if (t > o.duration + 1e-9) continue;
          const auto& s = sliding::at(r, t);
          table << o.dim << ',' << (rotation ? "on" : "off") << ',' << phi << ',' << s.t << ','
                << s.s << ',' << s.s_analytic << ','
                << (s.s_analytic > 0.0 ? (s.s - s.s_analytic) / s.s_analytic : 0.0) << '\n';
        }
        if (rotation == c.run.rotation && phi == c.run.friction_deg) {
          final_s = r.samples.back().s;
          requested_done = true;
        }
      }
      std::ostringstream png_name, title;
      png_name << "sliding_" << c.run.dim << "d_" << mode_name(rotation) << ".png";
      title << (rotation ? "with rotation" : "without rotation") << ", " << c.run.dim << "D, slope "
            << c.run.slope_deg << "°";
      const std::string png = (out / png_name.str()).string();
      if (plot(png, title.str(), curves))
        std::cout << "plot: " << png << "\n";
      else
        std::cout << "plot skipped (python3 with matplotlib not available); CSVs in " << c.out
                  << "\n";
    }
    std::cout << "error table: " << (out / "sweep_errors.csv").string() << "\n";
    if (!requested_done) {
      std::cout << "sliding_particle: " << tag(c.run) << "\n";
      const auto r = simulate(c.run, false);
      report(c.run, r);
      final_s = r.samples.back().s;
    }
  }
  std::printf("s=%.9g\n", final_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const bpcm::error& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bpcm: " << e.what() << "\n";
    return 1;
  }
}
