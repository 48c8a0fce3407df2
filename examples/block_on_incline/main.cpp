// A block on a fixed inclined block, in contact by CDEM semi-springs (docs/theory.md §5): it stays
// put or slides depending on the slope, the interface friction and the interface cohesion.
// See docs/coupling.md for the set-up, the expectation and the measured errors.
//
//   block_on_incline [--dim 2|3] [--slope-deg 30] [--friction-deg 20] [--cohesion 0]
//                    [--time 1.0] [--csv FILE] [--out DIR] [--checkpoint-every SECONDS]
//                    [--restart FILE]
//
// Writes the CSV t,s,s_analytic (distance slid along the slope, metres); the last line of
// stdout is s=<distance slid along the slope at the final time, metres>. --checkpoint-every
// writes <--out or .>/block_on_incline_checkpoint_<step>.bpcm; --restart FILE continues one to
// --time (the absolute end time), the CSV continued, with the same last line.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/io/csv.hpp"
#include "cli.hpp"
#include "restart.hpp"
#include "scenes/incline_case.hpp"

namespace {

namespace fs = std::filesystem;

struct command_line {
  incline::options run;
  std::string csv;
  std::string out;
  examples::restart_options restart;  ///< --checkpoint-every, --restart
};

command_line parse(int argc, char** argv) {
  command_line c;
  examples::command_line cli("block_on_incline",
                             "block_on_incline [--dim 2|3] [--slope-deg 30] [--friction-deg 20]"
                             " [--cohesion 0] [--time 1.0] [--csv FILE] [--out DIR]");
  cli.option("--dim", [&](const std::string& v) {
    c.run.dim = static_cast<int>(cli.integer("--dim", v, 2, 3));
  });
  cli.option("--slope-deg",
             [&](const std::string& v) { c.run.slope_deg = cli.number("--slope-deg", v); });
  cli.option("--friction-deg",
             [&](const std::string& v) { c.run.friction_deg = cli.number("--friction-deg", v); });
  cli.option("--cohesion",
             [&](const std::string& v) { c.run.cohesion = cli.number("--cohesion", v); });
  cli.option("--time", [&](const std::string& v) {
    c.run.duration = cli.number("--time", v);
    bpcm::require(c.run.duration > 0.0 && c.run.duration <= 100.0,
                  "block_on_incline: --time must be in (0, 100] s, got ", v);
  });
  cli.option("--csv", [&](const std::string& v) { c.csv = v; });
  cli.option("--out", [&](const std::string& v) { c.out = v; });
  c.restart.add_to(cli);
  cli.parse(argc, argv);
  if (c.csv.empty() && !c.out.empty()) c.csv = (fs::path(c.out) / "block_on_incline.csv").string();
  return c;
}

template <int D>
int run(const command_line& c) {
  const incline::options& o = c.run;
  const incline::prediction p = incline::predict(o);
  std::printf(
      "block_on_incline: %dD, slope %g deg, interface friction %g deg, cohesion %g Pa, "
      "block %g m, t = %g s\n",
      D, o.slope_deg, o.friction_deg, o.cohesion, o.size, o.duration);
  std::printf(
      "driving m g sin(theta) = %.6g N, resistance cj A + m g cos(theta) tan(phi) = %.6g N"
      " -> %s\n",
      p.driving, p.resistance,
      p.holds() ? "holds" : "slides (brittle bond: frictional acceleration)");
  const std::vector<std::string> columns{"t", "s", "s_analytic"};
  std::optional<bpcm::csv_writer> csv;  // a restart continues the history instead (below)
  if (!c.csv.empty() && !c.restart.restarting()) {
    const fs::path path(c.csv);
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    csv.emplace(path, columns);
  }
  // --restart: the model, the start centroid, the sample cursor and the CSV length come back
  // from the checkpoint; --time stays the absolute end time.
  auto restore = [&](auto& m, incline::loop_state<D>& state) {
    const auto x = examples::restore(m, c.restart, "block_on_incline", o.duration);
    if (!x) return false;
    const std::vector<double> start = x->template get_all<double>("start");
    bpcm::require(start.size() == D, "block_on_incline: --restart ", c.restart.restart.string(),
                  " holds a ", start.size(), "D state, this is a ", D, "D run");
    for (int k = 0; k < D; ++k) state.start[k] = start[k];
    state.next_sample = x->template get<double>("next_sample");
    if (!c.csv.empty()) csv.emplace(c.csv, columns, x->template get<std::uint64_t>("csv_bytes"));
    return true;
  };
  const incline::loop_state<D>* now = nullptr;
  auto checkpoint = examples::checkpoints(
      c.restart, c.out.empty() ? fs::path(".") : fs::path(c.out), "block_on_incline",
      [&](bpcm::checkpoint_extras& x) {
        x.put("start", std::vector<double>(now->start.data(), now->start.data() + D));
        x.put("next_sample", now->next_sample);
        if (csv) x.put("csv_bytes", static_cast<std::uint64_t>(csv->bytes()));
      });
  auto after_step = [&](const auto& m, const incline::loop_state<D>& state) {
    now = &state;
    checkpoint(m);
  };
  const incline::result r = incline::run<D>(
      o,
      [&](double t, double s) {
        if (csv) csv->row({t, s, p.distance(t)});
      },
      restore, after_step);
  const double expected = p.distance(r.time);
  std::printf("steps %lld, dt = %.4g s, %zu block contacts at the end\n", r.steps, r.dt,
              r.contacts);
  if (expected > 0.0)
    std::printf("s = %.6g m, analytic a t^2/2 = %.6g m (a = %.6g m/s^2), error %+.3f %%\n", r.s,
                expected, p.frictional_acceleration, 100.0 * (r.s / expected - 1.0));
  else
    std::printf("s = %.6g m (expected to stay put)\n", r.s);
  if (csv) std::printf("curve written to %s\n", c.csv.c_str());
  std::printf("s=%.9g\n", r.s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main([&] {
    const command_line c = parse(argc, argv);
    return c.run.dim == 2 ? run<2>(c) : run<3>(c);
  });
}
