#pragma once
// The rock–soil aggregate slope of the seed paper (§4.3, Figs. 9–11) as a scene builder, shared
// by the example and the tests. See docs/examples/rsa_slope.md for the geometry and why.
//
// Geometry in units of the slope height H (x right, y up):
//  - a fixed bed: a back wall x ∈ [−0.15, 0] above y = 0.85; a slab under the sliding surface,
//    the plane from (0, 1) down to (5/3, 0) (31°, steeper than the soil's 20° friction); a flat
//    run-out floor y = 0 from x = 5/3 to 4.5;
//  - a soil layer on the sliding surface up to the ground surface from (0, 1.267) to the toe
//    (2, 0) (32.3°): 0.27 H thick at the back, 0.2 H near the toe, made of bonded particles;
//  - rock blocks embedded in the soil: quadrilaterals 0.1 H × 0.06 H, tilted with the slope
//    and made irregular by ±10 % corner offsets, meshed with tri3.
// The soil cannot stand on 31° with φ = 20° once its bonds (c = T = 10 kPa) give way, and
// c/(γ H) ≈ 0.017 at H = 30 m is far below what would hold it, so failure starts in the soil
// and carries the blocks, which ride in it, down the plane and onto the run-out floor.

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/geometry/region.hpp"
#include "bpcm/law.hpp"
#include "bpcm/particle/packing.hpp"
#include "bpcm/solve/model.hpp"
#include "landslide_common.hpp"

namespace rsa {

struct config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;  // rock blocks are elastic: never replaced
};
using model = bpcm::model<config>;

/// Contact material ids.
enum : int { soil = 0, bed = 1, rock = 2 };

struct geometry {
  double height = 30.0;          ///< H (m)
  int particles = 2000;          ///< soil particles (target count of the packing)
  int blocks = 3;                ///< rock blocks
  int cells_x = 3, cells_y = 2;  ///< quads per block (two tri3 each)
  std::uint64_t seed = 1;
  /// κ of the block–block penalty springs (k_n = κ E/h). A numerical choice, not a material
  /// property: 0.1 in the small case keeps the rock-on-bed springs from setting the time step.
  double block_penalty = 1.0;
  double porosity = 0.2;  ///< of the soil packing
  /// false: bed and blocks only, for a model that a checkpoint is about to fill (the packing of
  /// the paper's scene takes minutes and the checkpoint holds the particles anyway).
  bool soil = true;
};

/// The small case: H = 30 m, 3 blocks of 4 tri3, 800 particles (mean radius ≈ 0.33 m).
inline geometry small() {
  return {30.0, 800, 3, 2, 1, 1, 0.1};
}
/// The paper's case: 19 blocks, 728 tri3 (11 blocks of 5×4 quads, 8 of 6×3), ~23,400 particles.
inline geometry paper() {
  return {100.0, 23400, 19, 5, 4, 1, 1.0, 0.25};
}

struct scene {
  bpcm::index first_free_node = 0;  ///< bed nodes come first
  std::vector<bpcm::index> rock_bodies;
  std::vector<landslide::monitor_point> monitors;
  double mean_radius = 0.0;
  std::size_t bonds = 0;
};

/// Bed (fixed), rock blocks and the bonded soil; gravity on. Materials as in §4.3.
inline scene build(model& m, const geometry& g) {
  using bpcm::vec;
  const double H = g.height;
  auto at = [H](double x, double y) { return vec<2>(H * x, H * y); };
  const double l1 = 5.0 / 3.0, top = 38.0 / 30.0, toe = 2.0;
  scene s;

  // Rock (§4.3): ρ 2500, E 10 GPa, ν 0.25, linear elastic. The bed uses the same rock.
  const bpcm::block_material<bpcm::linear_elastic> rock_material{
      2500.0,
      {bpcm::elastic_moduli::from_young_poisson(10e9, 0.25)},
      landslide::element_damping_ratio};
  const double cell = 0.05 * H;  // bed element size
  auto cells = [cell](double length) { return std::max(1, static_cast<int>(length / cell)); };
  const auto wall =
      m.add_block(landslide::quad_mesh({at(-0.15, 0.85), at(0, 0.85), at(0, 1.5), at(-0.15, 1.5)},
                                       1, cells(0.65 * H)),
                  rock_material, bed);
  const auto slab = m.add_block(
      landslide::quad_mesh({at(0, 0.85), at(l1, -0.15), at(l1, 0), at(0, 1)}, cells(1.95 * H), 1),
      rock_material, bed);
  const auto floor =
      m.add_block(landslide::quad_mesh({at(l1, -0.15), at(4.5, -0.15), at(4.5, 0), at(l1, 0)},
                                       cells((4.5 - l1) * H), 1),
                  rock_material, bed);
  for (auto b : {wall, slab, floor}) m.fix_body(b);
  s.first_free_node = m.blocks.nodes.size();

  // Rock blocks along the layer: one row at mid-depth (small) or two rows at 30 % and 70 % of
  // the layer (paper scale, 10 + 9 blocks staggered).
  std::mt19937_64 rng(g.seed);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  struct placement {
    double x, depth;
  };
  std::vector<placement> places;
  if (g.blocks <= 5) {
    for (int i = 0; i < g.blocks; ++i) places.push_back({0.35 + 1.1 * (i + 0.5) / g.blocks, 0.5});
  } else {
    const int lower = (g.blocks + 1) / 2, upper = g.blocks - lower;
    for (int i = 0; i < lower; ++i) places.push_back({0.15 + 1.35 * i / (lower - 1.0), 0.3});
    for (int i = 0; i < upper; ++i) places.push_back({0.225 + 1.35 * i / (lower - 1.0), 0.7});
  }
  const double angle = std::atan2(1.0, l1);  // bed inclination
  const vec<2> along(std::cos(angle), -std::sin(angle)), across(std::sin(angle), std::cos(angle));
  std::vector<std::vector<Eigen::Vector2d>> holes;
  for (std::size_t i = 0; i < places.size(); ++i) {
    const double x = places[i].x;
    const double y_bed = 1.0 - x / l1, y_top = top * (1.0 - x / toe);
    const vec<2> centre = at(x, y_bed + places[i].depth * (y_top - y_bed));
    const double a = 0.05 * H, b = 0.03 * H;  // half sizes along and across the slope
    std::array<vec<2>, 4> c;
    const double sa[4] = {-1, 1, 1, -1}, sb[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k)
      c[k] = centre + (sa[k] * a * (1 + jitter(rng))) * along +
             (sb[k] * b * (1 + jitter(rng))) * across;
    // Paper scale: 11 blocks of 5×4 quads, the others 6×3 (728 tri3 in all).
    int nx = g.cells_x, ny = g.cells_y;
    if (g.blocks == 19 && i >= 11) nx = 6, ny = 3;
    const auto body = m.add_block(landslide::quad_mesh(c, nx, ny), rock_material, rock);
    s.rock_bodies.push_back(body);
    holes.push_back({c.begin(), c.end()});
  }
  // P1–P3: the node nearest the centre of the first, middle and last block (upper, middle and
  // lower part of the slope).
  const std::vector<std::size_t> picks{0, s.rock_bodies.size() / 2, s.rock_bodies.size() - 1};
  const char* names[] = {"P1", "P2", "P3"};
  for (std::size_t k = 0; k < 3 && k < s.rock_bodies.size(); ++k) {
    const auto& body = m.blocks.bodies[s.rock_bodies[picks[k]]];
    vec<2> centre = vec<2>::Zero();
    for (auto n = body.first_node; n < body.first_node + body.node_count; ++n)
      centre += m.blocks.nodes.x[n];
    centre /= static_cast<double>(body.node_count);
    bpcm::index best = body.first_node;
    for (auto n = body.first_node; n < body.first_node + body.node_count; ++n)
      if ((m.blocks.nodes.x[n] - centre).norm() < (m.blocks.nodes.x[best] - centre).norm())
        best = n;
    s.monitors.push_back({names[k], best});
  }

  bpcm::contact_material soil_c{0.1e9, 0.3, 20.0, 10e3, 10e3, landslide::soil_restitution};
  bpcm::contact_material rock_c{10e9, 0.25, 20.0, 0.0, 0.0, landslide::rock_restitution};
  // The sliding surface: soil on rock with the soil's friction and no bond.
  bpcm::contact_material bed_c{10e9, 0.25, 20.0, 0.0, 0.0, landslide::rock_restitution};
  m.set_contact(soil, soil, bpcm::brittle_mohr_coulomb::particle_particle(soil_c, soil_c));
  m.set_contact(soil, rock, bpcm::brittle_mohr_coulomb::particle_block(soil_c, rock_c));
  m.set_contact(soil, bed, bpcm::brittle_mohr_coulomb::particle_block(soil_c, bed_c));
  // Block–block (rock on bed, rock on rock): semi-springs with the rock's stiffness.
  m.set_contact(rock, rock, bpcm::brittle_mohr_coulomb::from(rock_c));
  m.set_contact(rock, bed, bpcm::brittle_mohr_coulomb::from(rock_c));
  m.set_contact(bed, bed, bpcm::brittle_mohr_coulomb::from(bed_c));
  m.set_gravity(vec<2>(0, -9.81));
  m.settings.replacement = false;  // elastic blocks do not fail
  m.settings.block_penalty = g.block_penalty;
  if (!g.soil) return s;

  // Soil (§4.3): ρ 2000, E 0.1 GPa, ν 0.3, c 10 kPa, T 10 kPa, φ 20°, bonded particles.
  bpcm::polygon_region region;
  region.outer = {at(0, 1), at(l1, 0), at(toe, 0), at(0, top)};
  region.holes = holes;
  bpcm::packing_params pp;
  pp.count = g.particles;
  pp.porosity = g.porosity;
  pp.seed = g.seed;
  const auto pack = bpcm::pack_region<2>(region, pp, bpcm::pocm{});
  s.mean_radius = pack.mean_radius;
  for (std::size_t i = 0; i < pack.centres.size(); ++i)
    m.add_particle(pack.centres[i], pack.radii[i], 2000.0, soil);

  bpcm::pocm broad;
  for (const auto& [i, j] : pack.touching_pairs(broad, 0.05)) m.bond(i, j);
  s.bonds = m.history().size();
  // Broad-phase candidates reused until something moved an eighth of a mean radius (a skin of
  // a quarter radius): speed only, the contacts found are the same (model_settings).
  m.settings.verlet_skin = 0.25 * s.mean_radius;
  return s;
}

}  // namespace rsa
