// The 2D granular column collapse (Lajeunesse, Monnier & Homsy 2005; Lube et al. 2005; the 2D
// DEM of K. Kumar's thesis, ch. 4): a rectangular column of width L0 and height H0 = a·L0 of
// polydisperse discs, deposited under gravity against a fixed left wall and a gate, released by
// removing the gate at t = 0, spreading on a rough horizontal base of fixed discs.
// docs/examples/column_collapse.md describes the set-up and the results.
//
//   column_collapse [--aspect 2] [--grains 2000] [--seed 1] [--out DIR] ...  (--help lists all)
//
// Stages: (1) grains of diameter uniform in [0.8, 1.2]·d are placed on a loose lattice inside
// the box [0, L0] and rain onto the base under gravity (contact dashpot only), then come to rest
// with local damping; (2) the grains whose top lies above H0 are removed and the rest is put in
// a fresh system with a base long enough for the run-out, settled again; (3) the gate is taken
// away and the flow runs until its kinetic energy has dropped below --ke-fraction of its peak
// (after at least --min-time), or until --max-time (both in τ = √(H0/g)). The kinetic energy
// that decides is that of the main mass (below; it must hold 80 % of the grains, as a deposit
// at rest does, not one of the clusters of the flow); its peak is that of all grains.
//
// Run-out: L_f = front (x + r) of the farthest grain of the main mass, the largest set of grains
// connected through grain–grain contacts (Kumar's definition; a gap of up to --connect-gap·d
// still connects); H_f = highest top (y + r) of the main mass above the base. Writes
// DIR/a<a>_series.csv, DIR/a<a>_deposit.csv (grains after the collapse), DIR/a<a>_initial.csv
// (grains at release) and DIR/a<a>_profile.csv (deposit surface); the last line of stdout is
// `key=value` pairs (a, n, L0, H0, Lf_L0, dL_L0, Hf_L0, ...).

#include <algorithm>
#include <bpcm/core/error.hpp>
#include <bpcm/core/mesh.hpp>
#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/damping.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/law/viscous_damping.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "cli.hpp"

namespace {

using vec2 = bpcm::vec<2>;
using column_system =
    bpcm::dem_system<2, bpcm::linear_spring_dashpot, bpcm::viscous_normal_damping, bpcm::pocm>;

constexpr int grain_material = 0;       // grains and base discs
constexpr int wall_material = 1;        // the left wall and the gate (blocks)
constexpr double size_spread = 0.2;     // diameters uniform in [1 − w, 1 + w]·d (0.92–1.38 mm)
constexpr double packing_guess = 0.80;  // solid fraction used only to size L0 and the lattice

struct options {
  double aspect = 2.0;
  long grains = 2000;           ///< target number of discs in the column
  double d = 1.15e-3;           ///< mean diameter (m)
  double density = 2500.0;      ///< kg/m³ (mass per metre of thickness ρπr²)
  double kn = 0.0;              ///< normal stiffness per metre of thickness (0: 2e5·ρ g d)
  double kt_ratio = 1.0;        ///< kt / kn
  double mu = 0.53;             ///< grain–grain and grain–base friction
  double mu_wall = 0.466;       ///< grain–wall (left wall, gate) friction
  double wall_stiffness = 2.5;  ///< wall kn / grain kn
  double restitution = 0.75;
  double safety = 0.2;        ///< time step = safety × the library's critical step
  double ke_fraction = 1e-4;  ///< the flow has stopped below this fraction of the peak KE
  double min_time = 2.0;      ///< in τ
  double max_time = 12.0;     ///< in τ
  double base_length = 0.0;   ///< base length in L0 (0: from the Kumar law, 2.5× its run-out)
  double skin = 0.25;         ///< Verlet skin in d
  double connect_gap = 0.05;  ///< largest gap (in d) that still connects two grains of the mass
  unsigned long seed = 1;
  double g = 9.81;
  std::string out = "out/column_collapse";
};

options parse(int argc, char** argv) {
  options o;
  examples::command_line line(
      "column_collapse",
      "column_collapse [--aspect 2] [--grains 2000] [--seed 1] [--diameter 1.15e-3]"
      " [--density 2500] [--kn N_PER_M] [--kt-ratio 1] [--friction 0.53] [--wall-friction 0.466]"
      " [--wall-stiffness 2.5] [--restitution 0.75] [--safety 0.2] [--ke-fraction 1e-4]"
      " [--min-time 2] [--max-time 12] [--base-length L0S] [--skin 0.25] [--connect-gap 0.05]"
      " [--out DIR]");
  line.option("--aspect", [&](const std::string& v) {
    o.aspect = line.positive("--aspect", v);
    bpcm::require(o.aspect >= 0.1 && o.aspect <= 20.0,
                  "column_collapse: --aspect must be in [0.1, 20], got ", v);
  });
  line.option("--grains", [&](const std::string& v) {
    o.grains = static_cast<long>(line.integer("--grains", v, 50, 200000));
  });
  line.option("--seed", [&](const std::string& v) {
    o.seed = static_cast<unsigned long>(line.integer("--seed", v, 0, 4294967295LL));
  });
  line.option("--diameter", [&](const std::string& v) { o.d = line.positive("--diameter", v); });
  line.option("--density",
              [&](const std::string& v) { o.density = line.positive("--density", v); });
  line.option("--kn", [&](const std::string& v) { o.kn = line.positive("--kn", v); });
  line.option("--kt-ratio", [&](const std::string& v) {
    o.kt_ratio = line.number("--kt-ratio", v);
    bpcm::require(o.kt_ratio >= 0.0 && o.kt_ratio <= 1.0,
                  "column_collapse: --kt-ratio must be in [0, 1], got ", v);
  });
  line.option("--friction", [&](const std::string& v) {
    o.mu = line.number("--friction", v);
    bpcm::require(o.mu >= 0.0 && o.mu <= 10.0,
                  "column_collapse: --friction must be in [0, 10], got ", v);
  });
  line.option("--wall-friction", [&](const std::string& v) {
    o.mu_wall = line.number("--wall-friction", v);
    bpcm::require(o.mu_wall >= 0.0 && o.mu_wall <= 10.0,
                  "column_collapse: --wall-friction must be in [0, 10], got ", v);
  });
  line.option("--wall-stiffness", [&](const std::string& v) {
    o.wall_stiffness = line.positive("--wall-stiffness", v);
  });
  line.option("--restitution", [&](const std::string& v) {
    o.restitution = line.number("--restitution", v);
    bpcm::require(o.restitution > 0.0 && o.restitution <= 1.0,
                  "column_collapse: --restitution must be in (0, 1], got ", v);
  });
  line.option("--safety", [&](const std::string& v) {
    o.safety = line.number("--safety", v);
    bpcm::require(o.safety > 0.0 && o.safety <= 1.0,
                  "column_collapse: --safety must be in (0, 1], got ", v);
  });
  line.option("--ke-fraction", [&](const std::string& v) {
    o.ke_fraction = line.number("--ke-fraction", v);
    bpcm::require(o.ke_fraction > 0.0 && o.ke_fraction < 1.0,
                  "column_collapse: --ke-fraction must be in (0, 1), got ", v);
  });
  line.option("--min-time", [&](const std::string& v) {
    o.min_time = line.number("--min-time", v);
    bpcm::require(o.min_time >= 0.0, "column_collapse: --min-time must be >= 0, got ", v);
  });
  line.option("--max-time",
              [&](const std::string& v) { o.max_time = line.positive("--max-time", v); });
  line.option("--base-length",
              [&](const std::string& v) { o.base_length = line.positive("--base-length", v); });
  line.option("--skin", [&](const std::string& v) {
    o.skin = line.number("--skin", v);
    bpcm::require(o.skin >= 0.0 && o.skin <= 2.0, "column_collapse: --skin must be in [0, 2], got ",
                  v);
  });
  line.option("--connect-gap", [&](const std::string& v) {
    o.connect_gap = line.number("--connect-gap", v);
    bpcm::require(o.connect_gap >= 0.0 && o.connect_gap <= 1.0,
                  "column_collapse: --connect-gap must be in [0, 1], got ", v);
  });
  line.option("--out", [&](const std::string& v) { o.out = v; });
  line.parse(argc, argv);
  bpcm::require(o.max_time > o.min_time, "column_collapse: --max-time (", o.max_time,
                ") must exceed --min-time (", o.min_time, ")");
  if (o.kn == 0.0) o.kn = 2e5 * o.density * o.g * o.d;
  return o;
}

/// A fixed rectangle [x0, x1] × [y0, y1] as two triangles (counter-clockwise).
bpcm::simplex_mesh<2> rectangle(double x0, double y0, double x1, double y1) {
  bpcm::simplex_mesh<2> m;
  m.nodes = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  m.cells = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

struct grain {
  vec2 x;
  double r;
};

/// The geometry every stage shares.
struct column {
  double L0 = 0.0, H0 = 0.0, tau = 0.0;
  double floor = 0.0;  ///< top of the base discs (their centres lie at y = 0)
  double base_end = 0.0;
};

/// A system with the contact laws, the rough base from x = 0 to `base_end`, the left wall and
/// the gate (height `wall_top`); returns the index of the gate's first block node.
bpcm::index build_scene(column_system& sys, const options& o, const column& c, double wall_top) {
  const double kn = o.kn, kw = o.wall_stiffness * o.kn;
  sys.set_contact(grain_material, grain_material,
                  bpcm::linear_spring_dashpot::params(kn, o.kt_ratio * kn, 0.0, 0.0, o.mu));
  sys.set_contact(grain_material, wall_material,
                  bpcm::linear_spring_dashpot::params(kw, o.kt_ratio * kw, 0.0, 0.0, o.mu_wall));
  sys.gravity = vec2(0.0, -o.g);
  sys.skin = bpcm::verlet_skin<2>(o.skin * o.d);
  sys.integrate_orientation = false;  // discs: nobody reads the angle
  // Rough base: touching discs of the mean diameter, frozen.
  const double rb = 0.5 * o.d;
  for (double x = rb; x < c.base_end; x += o.d)
    sys.freeze(sys.particles.add(vec2(x, 0.0), rb, o.density, grain_material));
  const double w = 2.0 * o.d;
  sys.add_block(rectangle(-w, -o.d, 0.0, wall_top), wall_material);
  const bpcm::index gate = sys.block_nodes.size();
  sys.add_block(rectangle(c.L0, -o.d, c.L0 + w, wall_top), wall_material);
  return gate;
}

double mean_grain_mass(const options& o) {
  return o.density * std::numbers::pi * 0.25 * o.d * o.d * (1.0 + size_spread * size_spread / 3.0);
}

/// Steps with local damping until the kinetic energy per grain is below 1e-7·m g d (at rest),
/// at most `limit` seconds; returns the time spent. Velocities are reset at the end.
double come_to_rest(column_system& sys, const options& o, const column& c, double limit,
                    long& steps) {
  const bpcm::local_damping damp(0.7);
  const double chunk = 0.02 * c.tau;
  const double eps = 1e-7 * mean_grain_mass(o) * o.g * o.d * static_cast<double>(o.grains);
  double t = 0.0;
  while (t < limit) {
    const auto n = static_cast<long>(std::ceil(chunk / sys.time_step()));
    for (long s = 0; s < n; ++s) sys.step_with(damp);
    steps += n;
    t += static_cast<double>(n) * sys.time_step();
    if (sys.particles.kinetic_energy() < eps) break;
  }
  sys.restart_from_rest();
  return t;
}

/// Keeps the time step at safety × the library's critical step for the current contacts (never
/// larger than before).
void update_time_step(column_system& sys, const options& o) {
  const double dt = sys.stable_time_step(o.safety);
  if (dt < sys.time_step()) sys.set_time_step(dt);
}

double max_overlap(const column_system& sys) {
  double m = 0.0;
  for (const auto& k : sys.contacts()) m = std::max(m, k.overlap);
  return m;
}

/// The main mass: the largest set of free grains connected through grain–grain contacts, a
/// contact being a gap of at most `gap` (a small tolerance keeps grains that rest against the
/// deposit but bounce off it by a hair at the moment of the check).
std::vector<char> main_mass(const column_system& sys, double gap) {
  const auto n = static_cast<std::size_t>(sys.particles.size());
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const auto& x = sys.particles.x;
  const auto& r = sys.particles.r;
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (!sys.particles.fixed[i]) r_max = std::max(r_max, r[i]);
  const double cell = 2.0 * r_max + gap;
  auto key = [&](long ix, long iy) {
    return (static_cast<long long>(ix) << 32) ^ (iy & 0xffffffffLL);
  };
  std::unordered_map<long long, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < n; ++i)
    if (!sys.particles.fixed[i])
      grid[key(static_cast<long>(std::floor(x[i].x() / cell)),
               static_cast<long>(std::floor(x[i].y() / cell)))]
          .push_back(i);
  for (std::size_t i = 0; i < n; ++i) {
    if (sys.particles.fixed[i]) continue;
    const auto ix = static_cast<long>(std::floor(x[i].x() / cell));
    const auto iy = static_cast<long>(std::floor(x[i].y() / cell));
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(key(ix + dx, iy + dy));
        if (it == grid.end()) continue;
        for (const std::size_t j : it->second)
          if (j > i && (x[j] - x[i]).norm() - r[i] - r[j] <= gap) parent[root(i)] = root(j);
      }
  }
  std::vector<std::size_t> size(n, 0);
  std::size_t best = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (sys.particles.fixed[i]) continue;
    const std::size_t r = root(i);
    if (++size[r] > (best == n ? 0 : size[best])) best = r;
  }
  std::vector<char> in(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!sys.particles.fixed[i] && best != n && root(i) == best) in[i] = 1;
  return in;
}

void write_grains(const std::string& path, const column_system& sys, const column& c,
                  const std::vector<char>& main) {
  std::ofstream f(path);
  bpcm::require(static_cast<bool>(f), "column_collapse: cannot write '", path, "'");
  f.precision(7);
  f << "x_L0,y_L0,r_L0,main\n";
  for (bpcm::index i = 0; i < sys.particles.size(); ++i) {
    if (sys.particles.fixed[i]) continue;
    const auto j = static_cast<std::size_t>(i);
    f << sys.particles.x[j].x() / c.L0 << ',' << (sys.particles.x[j].y() - c.floor) / c.L0 << ','
      << sys.particles.r[j] / c.L0 << ',' << (main.empty() ? 1 : int(main[j])) << '\n';
  }
  bpcm::require(static_cast<bool>(f), "column_collapse: writing '", path, "' failed");
}

std::string tag(double a) {
  std::ostringstream s;
  s << "a" << a;
  return s.str();
}

int run(const options& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(o.out);
  column c;
  const double grain_area = 0.25 * std::numbers::pi * o.d * o.d *
                            (1.0 + size_spread * size_spread / 3.0);  // mean disc area
  c.L0 = std::sqrt(static_cast<double>(o.grains) * grain_area / (packing_guess * o.aspect));
  c.H0 = o.aspect * c.L0;
  c.tau = std::sqrt(c.H0 / o.g);
  c.floor = 0.5 * o.d;
  bpcm::require(c.L0 >= 3.0 * o.d, "column_collapse: the column is only ", c.L0 / o.d,
                " diameters wide; raise --grains or lower --aspect");

  // ---- 1. deposition: a loose lattice rains onto the base between the wall and the gate ----
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto generated = static_cast<long>(std::ceil(1.12 * static_cast<double>(o.grains)));
  const double spacing = 1.04 * (1.0 + size_spread) * o.d;
  const long per_row = std::max(1L, static_cast<long>(std::floor(c.L0 / spacing)));
  const double margin = 0.5 * (c.L0 - static_cast<double>(per_row) * spacing);
  const long rows = (generated + per_row - 1) / per_row;
  const double lattice_top = c.floor + static_cast<double>(rows) * spacing;
  std::vector<grain> rain;
  for (long k = 0; k < generated; ++k) {
    const double r = 0.5 * o.d * (1.0 - size_spread + 2.0 * size_spread * unit(rng));
    const long row = k / per_row, col = k % per_row;
    const double free = 0.5 * spacing - r;  // room to shift inside the lattice cell
    const double x =
        margin + (static_cast<double>(col) + 0.5) * spacing + free * (2.0 * unit(rng) - 1.0);
    const double y = c.floor + (static_cast<double>(row) + 0.5) * spacing;
    rain.push_back({vec2(x, y), r});
  }
  long steps = 0;
  column cd = c;
  cd.base_end = c.L0 + 2.0 * o.d;
  double dt_min = std::numeric_limits<double>::infinity();
  std::vector<grain> column_grains;
  double packing = 0.0;
  {
    column_system dep{bpcm::viscous_normal_damping(o.restitution)};
    build_scene(dep, o, cd, lattice_top + 2.0 * o.d);
    for (const grain& gr : rain) dep.particles.add(gr.x, gr.r, o.density, grain_material);
    dep.use_stable_time_step(o.safety);
    // Free fall of the top row onto the settled column, then half a τ more with the dashpots.
    const double fall = std::sqrt(2.0 * (lattice_top - c.floor - 0.9 * c.H0) / o.g) + 0.5 * c.tau;
    const double chunk = 0.02 * c.tau;
    while (dep.time < fall) {
      const auto n = static_cast<long>(std::ceil(chunk / dep.time_step()));
      for (long s = 0; s < n; ++s) dep.step();
      steps += n;
      update_time_step(dep, o);
    }
    const double rest = come_to_rest(dep, o, cd, 6.0 * c.tau, steps);
    update_time_step(dep, o);
    dt_min = dep.time_step();
    double top = 0.0;
    for (bpcm::index i = 0; i < dep.particles.size(); ++i) {
      if (dep.particles.fixed[i]) continue;
      const auto j = static_cast<std::size_t>(i);
      top = std::max(top, dep.particles.x[j].y() + dep.particles.r[j] - c.floor);
      if (dep.particles.x[j].y() + dep.particles.r[j] - c.floor <= c.H0)
        column_grains.push_back({dep.particles.x[j], dep.particles.r[j]});
    }
    bpcm::require(top >= c.H0, "column_collapse: the deposit is only ", top / c.H0,
                  " of H0 high; the packing is looser than assumed");
    double solid = 0.0;
    for (const grain& gr : column_grains) solid += std::numbers::pi * gr.r * gr.r;
    packing = solid / (c.L0 * c.H0);
    std::printf(
        "deposition: %ld grains rained, %zu kept below H0 = %.4g m (deposit top %.4g H0),"
        " %.3g s falling + %.3g s to rest, solid fraction %.3f\n",
        generated, column_grains.size(), c.H0, top / c.H0, fall, rest, packing);
    std::fflush(stdout);
  }

  // ---- 2. the column on the long base, settled again ----
  const double law = o.aspect <= 2.3 ? 1.67 * o.aspect : 2.5 * std::pow(o.aspect, 2.0 / 3.0);
  c.base_end = o.base_length > 0.0 ? o.base_length * c.L0 : c.L0 * (1.0 + 2.5 * law) + 20.0 * o.d;
  column_system sys{bpcm::viscous_normal_damping(o.restitution)};
  const bpcm::index gate = build_scene(sys, o, c, c.floor + c.H0 + 2.0 * o.d);
  const bpcm::index base_discs = sys.particles.size();
  for (const grain& gr : column_grains) sys.particles.add(gr.x, gr.r, o.density, grain_material);
  const auto n_grains = static_cast<long>(column_grains.size());
  sys.set_time_step(dt_min, true);  // then checked against this system's contacts
  update_time_step(sys, o);
  come_to_rest(sys, o, c, 2.0 * c.tau, steps);
  update_time_step(sys, o);
  write_grains(o.out + "/" + tag(o.aspect) + "_initial.csv", sys, c, {});

  // ---- 3. release: the gate goes far above the column; run until the flow has stopped ----
  for (bpcm::index n = gate; n < gate + 4; ++n) sys.block_nodes.x[n].y() += 10.0 * c.H0 + 1.0;
  sys.invalidate();
  sys.time = 0.0;
  std::ofstream series(o.out + "/" + tag(o.aspect) + "_series.csv");
  bpcm::require(static_cast<bool>(series), "column_collapse: cannot write the series in '", o.out,
                "'");
  series.precision(7);
  series << "t_tau,ke,ke_main,ke_main_peak_fraction,main_grains,front_main_L0,front_all_L0,max_"
            "overlap_d\n";
  const double sample = 0.01 * c.tau;
  double ke_peak = 0.0, overlap_max = 0.0;
  long lost = 0, flow_steps = 0;
  bool stopped = false;
  long samples = 0;
  while (sys.time < o.max_time * c.tau) {
    const auto n = static_cast<long>(std::ceil(sample / sys.time_step()));
    for (long s = 0; s < n; ++s) sys.step();
    flow_steps += n;
    ++samples;
    const double ke = sys.particles.kinetic_energy();
    ke_peak = std::max(ke_peak, ke);
    const double ov = max_overlap(sys);
    overlap_max = std::max(overlap_max, ov);
    double front = 0.0;
    for (bpcm::index i = base_discs; i < sys.particles.size(); ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (sys.particles.fixed[i]) continue;
      if (sys.particles.x[j].y() < -3.0 * o.d) {  // fell off the end of the base
        sys.freeze(i);
        sys.particles.v[j].setZero();
        sys.particles.w[j] = 0.0;
        ++lost;
        continue;
      }
      front = std::max(front, sys.particles.x[j].x() + sys.particles.r[j]);
    }
    // Kinetic energy of the main mass: grains ejected from it may roll on along the base long
    // after the deposit has stopped; they do not count for L_f, nor for the end of the flow.
    const std::vector<char> in_main = main_mass(sys, o.connect_gap * o.d);
    double ke_main = 0.0, front_main = 0.0;
    long main_count = 0;
    for (bpcm::index i = base_discs; i < sys.particles.size(); ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (!in_main[j]) continue;
      ++main_count;
      front_main = std::max(front_main, sys.particles.x[j].x() + sys.particles.r[j]);
      ke_main += 0.5 * sys.particles.m[j] * sys.particles.v[j].squaredNorm() +
                 0.5 * sys.particles.inertia[j] * sys.particles.w[j] * sys.particles.w[j];
    }
    series << sys.time / c.tau << ',' << ke << ',' << ke_main << ',' << ke_main / ke_peak << ','
           << main_count << ',' << front_main / c.L0 << ',' << front / c.L0 << ',' << ov / o.d
           << '\n';
    if (samples % 5 == 0) update_time_step(sys, o);
    // While it flows the mass breaks into clusters; the deposit is one again at rest.
    const bool one_mass = static_cast<double>(main_count) >= 0.8 * static_cast<double>(n_grains);
    if (sys.time >= o.min_time * c.tau && one_mass && ke_main < o.ke_fraction * ke_peak) {
      stopped = true;
      break;
    }
  }
  series.close();

  // ---- measure the deposit ----
  const std::vector<char> main = main_mass(sys, o.connect_gap * o.d);
  double lf = 0.0, hf = 0.0;
  long in_main = 0;
  std::vector<double> fronts;
  for (bpcm::index i = base_discs; i < sys.particles.size(); ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (sys.particles.fixed[i]) continue;
    fronts.push_back(sys.particles.x[j].x() + sys.particles.r[j]);
    if (!main[j]) continue;
    ++in_main;
    lf = std::max(lf, sys.particles.x[j].x() + sys.particles.r[j]);
    hf = std::max(hf, sys.particles.x[j].y() + sys.particles.r[j] - c.floor);
  }
  std::sort(fronts.begin(), fronts.end());
  const double l99 =
      fronts.empty() ? 0.0 : fronts[static_cast<std::size_t>(0.99 * (fronts.size() - 1))];
  write_grains(o.out + "/" + tag(o.aspect) + "_deposit.csv", sys, c, main);
  // Surface profile of the main mass: highest grain top in bins of width d.
  {
    const auto bins = static_cast<std::size_t>(std::ceil(lf / o.d)) + 1;
    std::vector<double> h(bins, 0.0);
    for (bpcm::index i = base_discs; i < sys.particles.size(); ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (sys.particles.fixed[i] || !main[j]) continue;
      const vec2& x = sys.particles.x[j];
      const double r = sys.particles.r[j];
      const auto b0 = static_cast<std::size_t>(std::max(0.0, std::floor((x.x() - r) / o.d)));
      const auto b1 = std::min(bins - 1, static_cast<std::size_t>(std::floor((x.x() + r) / o.d)));
      for (std::size_t b = b0; b <= b1; ++b) h[b] = std::max(h[b], x.y() + r - c.floor);
    }
    std::ofstream f(o.out + "/" + tag(o.aspect) + "_profile.csv");
    bpcm::require(static_cast<bool>(f), "column_collapse: cannot write the profile in '", o.out,
                  "'");
    f.precision(7);
    f << "x_L0,h_L0\n";
    for (std::size_t b = 0; b < bins; ++b)
      f << (static_cast<double>(b) + 0.5) * o.d / c.L0 << ',' << h[b] / c.L0 << '\n';
  }
  double ov_sum = 0.0;
  long ov_n = 0;
  for (const auto& k : sys.contacts()) {
    ov_sum += k.overlap;
    ++ov_n;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf(
      "a=%.6g n=%ld main=%ld lost=%ld L0=%.6g H0=%.6g L0_d=%.4g packing=%.4f Lf_L0=%.5g"
      " dL_L0=%.5g Hf_L0=%.5g L99_L0=%.5g t_stop_tau=%.4g stopped=%d dt=%.4g steps=%ld"
      " flow_steps=%ld kn=%.4g max_overlap_d=%.4g mean_overlap_d=%.4g wall_s=%.1f\n",
      o.aspect, n_grains, in_main, lost, c.L0, c.H0, c.L0 / o.d, packing, lf / c.L0,
      (lf - c.L0) / c.L0, hf / c.L0, l99 / c.L0, sys.time / c.tau, stopped ? 1 : 0, sys.time_step(),
      steps + flow_steps, flow_steps, o.kn, overlap_max / o.d,
      ov_n > 0 ? ov_sum / static_cast<double>(ov_n) / o.d : 0.0, wall);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main([&] { return run(parse(argc, argv)); });
}
