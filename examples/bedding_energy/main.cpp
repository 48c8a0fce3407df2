// The energy budget of the bedding rock slope (examples/paper/bedding_slope, seed paper §4.4), 2D
// small scale: observe/energy_budget.hpp observes the slide and its break-up into particles and
// writes the budget as CSV (scripts/plot_energy_budget.py draws it; docs/reliability.md).
//
//   bedding_energy [--time SECONDS] [--particles N] [--every N] [--csv FILE]
//
// Ends with `steps=<n> replaced=<n> scale=<J> residual=<fraction> closure=<fraction>
// gain=<fraction> lift=<J>`: the largest |residual| and |residual + block dissipation| over the
// run and the largest energy gain apart from the clusters' lift, as fractions of the energy
// scale, and the potential energy the replacement added by lifting the mass centres.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "bpcm/observe/energy_budget.hpp"
#include "cli.hpp"
#include "scenes/bedding_scene.hpp"

int main(int argc, char** argv) {
  return examples::guarded_main([&] {
    double t_end = 3.0;
    long long particles = 12, every = 50;
    std::string csv_path = "energy_budget_bedding.csv";
    examples::command_line c("bedding_energy",
                             "bedding_energy [--time SECONDS] [--particles N] [--every N] "
                             "[--csv FILE]");
    c.option("--time", [&](const std::string& s) { t_end = c.positive("--time", s); })
        .option("--particles",
                [&](const std::string& s) { particles = c.integer("--particles", s, 1, 1000); })
        .option("--every",
                [&](const std::string& s) { every = c.integer("--every", s, 1, 1000000000); })
        .option("--csv", [&](const std::string& s) { csv_path = s; });
    c.parse(argc, argv);

    bedding::geometry g = bedding::small();
    g.particles_per_block = static_cast<int>(particles);
    bedding::model<2> m(g.seed);
    bedding::build<2>(m, g);
    m.use_stable_time_step();
    m.settle(0.2, 0.8);  // as bedding_slope: the body is placed at rest on the plane
    bpcm::energy_budget<2> budget(static_cast<int>(every));
    double worst = 0.0, worst_closure = 0.0, worst_gain = 0.0;
    auto track = [&](const auto&) {
      const bpcm::energy_row& r = budget.current();
      worst = std::max(worst, std::abs(r.residual));
      worst_closure = std::max(worst_closure, std::abs(r.residual + r.block_dissipation));
      worst_gain = std::max(worst_gain, r.accounted() - r.work_supports - r.replacement_potential -
                                            budget.initial().mechanical());
    };
    m.run_until(t_end, budget, track);
    std::ofstream csv(csv_path);
    bpcm::require(csv.good(), "bedding_energy: cannot write '", csv_path, "'");
    csv.precision(10);
    bpcm::energy_row::header(csv);
    for (const bpcm::energy_row& row : budget.rows) row.write(csv);
    budget.current().write(csv);
    const bpcm::energy_row& r = budget.current();
    const double scale = budget.scale();
    std::printf(
        "bedding_energy: potential released %.6g J, kinetic %.6g J, contacts took %.6g J, "
        "element viscosity %.6g J, block dissipation %.6g J, replacement %.6g J (kinetic %.6g of "
        "which lumping %.6g, strain %.6g, potential %.6g), preload %.6g J, step change %.6g J\n",
        budget.initial().potential - r.potential, r.kinetic_translation + r.kinetic_rotation,
        -r.work_contacts + r.preload, -r.work_viscous, r.block_dissipation, r.replacement,
        r.replacement_kinetic, r.replacement_lumping, -r.replaced_strain, r.replacement_potential,
        r.preload, r.step_change);
    std::printf(
        "steps=%lld replaced=%zu scale=%.6g residual=%.3g closure=%.3g gain=%.3g lift=%.6g\n",
        m.step_count, m.replacements.size(), scale, worst / scale, worst_closure / scale,
        worst_gain / scale, r.replacement_potential);
    return 0;
  });
}
