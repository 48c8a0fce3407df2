// Tutorial step 5: a small slope, with output.
//
// Steps 1–4 checked one mechanism each. A landslide model puts them together: a fixed bed, rock
// blocks that slide on it through block–block contacts (semi-springs between different bodies,
// couple/semi_spring.hpp), particles that roll and bounce on both, and, where a block fails,
// replacement. What a run is judged by is its output, so this step is about the observers that
// `run_until` calls after every step:
//  * `bpcm::every(dt, f)` thins an observer to one call per dt of simulated time;
//  * `bpcm::model_frames` writes ParaView frames (blocks, particles, contacts: one .vtu each) and
//    ties them together in one .pvd (open it in ParaView; scripts/plot_frames.py renders PNGs);
//  * `bpcm::global_monitor` writes a CSV history of kinetic energy, mass, counts and time step;
//  * `bpcm::energy_budget` books every joule: kinetic, strain and potential energy, and the work
//    of contacts, damping and supports (docs/reliability.md). Its residual is the check here: the
//    run must neither make nor lose energy beyond 0.1 % of the largest term.
//  * `bpcm::progress` prints a progress line (redrawn on a terminal, one summary line in a log).
// The program writes into the folder named by its argument (default step-05_output) and checks
// that the files are there and that the budget closes.
#include <algorithm>
#include <bpcm/bpcm.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

struct slope_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::mohr_coulomb_softening;  // the landslide law of steps 4 and the paper
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::random_cluster;
};

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "step-05_output";
  const double theta = 30.0 * std::numbers::pi / 180.0, t_end = 1.0, radius = 0.05;
  const Eigen::Rotation2Dd slope_frame(-theta);  // slope coordinates (s along, n normal) → x, y
  auto on_slope = [&](double s, double n) {
    return bpcm::vec<2>(slope_frame * bpcm::vec<2>(s, n));
  };
  auto rotated = [&](bpcm::simplex_mesh<2> mesh) {
    for (auto& x : mesh.nodes) x = slope_frame * x;
    return mesh;
  };

  bpcm::model<slope_config> m(/*seed*/ 1);
  bpcm::mohr_coulomb_softening::properties rock;
  rock.elastic = bpcm::elastic_moduli::from_young_poisson(1e8, 0.25);
  rock.cohesion = rock.tension = 1e6;  // strong: these blocks slide and do not break
  rock.friction_deg = 35.0;
  const bpcm::block_material<bpcm::mohr_coulomb_softening> stone{
      2500.0, bpcm::mohr_coulomb_softening::params(rock)};

  // Contact materials: 0 the bed, 1 the sliding blocks, 2 the particles.
  const auto bed =
      m.add_block(rotated(bpcm::structured_rectangle({-0.5, -0.3}, {4.0, 0.0}, 18, 1)), stone, 0);
  m.fix_body(bed);
  for (double s : {1.2, 1.8})
    m.add_block(rotated(bpcm::structured_rectangle({s, 0.0}, {s + 0.4, 0.3}, 2, 2)), stone, 1);
  for (int row = 0; row < 3; ++row)  // a heap of 12 particles up the slope, touching
    for (int k = 0; k < 4; ++k)
      m.add_particle(on_slope(0.2 + (2 * k + row % 2) * radius, (1 + 2 * row) * radius), radius,
                     2500.0, 2);

  bpcm::contact_material c;
  c.young = 1e8;
  c.friction_deg = 20.0;  // below the slope's 30°: the blocks slide
  c.restitution = 0.5;
  for (int a : {0, 1}) {
    for (int b : {0, 1}) m.set_contact(a, b, bpcm::brittle_mohr_coulomb::from(c));
    m.set_contact(a, 2, bpcm::brittle_mohr_coulomb::particle_block(c, c));
  }
  m.set_contact(2, 2, bpcm::brittle_mohr_coulomb::particle_particle(c, c));
  m.set_gravity({0.0, -9.81});
  m.use_stable_time_step();
  m.settle(0.05);  // placed at rest: the contacts take up the weight before the clock starts

  // The observers. `every` keeps a reference to `frames` (an lvalue), so frames.frames() counts.
  bpcm::model_frames frames(out, "step-05", /*contacts*/ true);
  bpcm::global_monitor globals(out / "globals.csv");
  bpcm::energy_budget<2> budget(/*keep every*/ 100);
  bpcm::progress line("step-05");
  double worst = 0.0;  // the largest |residual + block dissipation| of any step (see above)
  auto judge = [&](const auto& model) {
    const bpcm::energy_row& r = budget.current();
    worst = std::max(worst, std::abs(r.residual + r.block_dissipation));
    line.update(model.time, t_end, model.step_count, model.particles.size());
  };
  m.run_until(t_end, bpcm::every(0.1, frames), bpcm::every(0.02, globals), budget, judge);
  line.finish(m.time, t_end, m.step_count, m.particles.size());

  // The budget's rows as CSV (scripts/plot_energy_budget.py draws such a file).
  {
    std::ofstream csv(out / "energy.csv");
    bpcm::energy_row::header(csv);
    for (const bpcm::energy_row& r : budget.rows) r.write(csv);
  }
  auto lines = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::count(std::istreambuf_iterator<char>(in), {}, '\n');
  };
  const double released = budget.initial().potential - budget.current().potential;
  const bool files = std::filesystem::exists(frames.pvd()) && frames.frames() == 11 &&
                     std::filesystem::exists(out / "step-05_contacts_00010.vtu") &&
                     lines(out / "globals.csv") == 1 + 51 && lines(out / "energy.csv") > 1;
  std::printf(
      "step-05: %lld steps, %zu frames in %s, %td monitor rows; potential released %.4g J, "
      "kinetic %.4g J; worst budget residual %.2e of the scale %.4g J\n",
      m.step_count, frames.frames(), frames.pvd().string().c_str(), lines(out / "globals.csv") - 1,
      released, m.kinetic_energy(), worst / budget.scale(), budget.scale());
  return files && worst < 1e-3 * budget.scale() && released > 0.0 ? 0 : 1;
}
