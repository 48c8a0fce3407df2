#pragma once
// The bedding rock slope of the seed paper (§4.4, Figs. 12–13) as a scene builder, shared by the
// example and the tests. See docs/examples/bedding_slope.md.
//
// Geometry (x right, y up; 3D extrudes it over z ∈ [0, W]):
//  - a rigid bed: a slab under the bedding plane, which runs at β = 30° from (0, H) down to the
//    toe (H / tan β, 0), then a flat run-out floor y = 0;
//  - the slide body: a layer of thickness t on the plane, from 0.05 L_plane to 0.05 L_plane + L
//    along it, meshed with tri3 (tet4 in 3D) of strain-softening Mohr–Coulomb rock;
//  - the body–bed interface: φ = 15°, c = T = 0, by semi-spring contacts; tan 15° < tan 30°, so
//    the body slides from the start, and its front breaks where the bed turns at the toe.
// Failed elements (c or σt softened to 0, Eq. 14) are replaced by a random cluster of particles
// (couple/replacement.hpp) whose first contacts are bonded with the element's strength.

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/solve/model.hpp"
#include "landslide_common.hpp"

namespace bedding {

template <int D>
using config = landslide::breaking_rock_config<D>;
template <int D>
using model = bpcm::model<config<D>>;

enum : int { rock = 0, bed = 1 };

struct geometry {
  double height = 40.0;    ///< H: height of the bedding plane above the floor (m)
  double length = 50.0;    ///< L: length of the slide body along the plane (m)
  double thickness = 8.0;  ///< t (m)
  double width = 8.0;      ///< W (3D only, m)
  int cells_along = 10, cells_across = 2, cells_wide = 1;
  int particles_per_block = 12;
  // Rock (§4.4: E 30 GPa, c = T = 1 MPa); the small case scales them, see docs.
  double young = 30e9;
  double cohesion = 1e6;
  double tension = 1e6;
  std::uint64_t seed = 1;
  /// Contact restitution and element viscosity of the landslide examples (landslide_common.hpp);
  /// false: neither (e = 1, ξ = 0), the undamped scene.
  bool dissipative = true;
};

/// Small 2D case: 40 tri3, 12 particles per failed block, E 3 GPa, c = T = 0.1 MPa (scaled so
/// the step is 3× longer and the body breaks within seconds).
inline geometry small() {
  return {40.0, 50.0, 8.0, 8.0, 10, 2, 1, 12, 3e9, 0.1e6, 0.1e6, 1};
}
/// The paper's case: 144 tri3 (12 × 6 quads; the paper has 145 blocks), 100 particles per block,
/// the paper's materials.
inline geometry paper() {
  return {80.0, 100.0, 20.0, 8.0, 12, 6, 1, 100, 30e9, 1e6, 1e6, 1};
}
/// Small 3D case: 6 × 2 × 1 hexahedra of 6 tet4 (72 tet4), 8 spheres per failed block.
inline geometry small_3d() {
  return {40.0, 50.0, 8.0, 8.0, 6, 2, 1, 8, 3e9, 1e6, 1e6, 1};
}

struct scene {
  bpcm::index first_free_node = 0;
  bpcm::index body = 0;
  std::vector<landslide::monitor_point> monitors;
};

template <int D>
bpcm::simplex_mesh<D> mesh_of(const std::array<bpcm::vec<2>, 4>& c, int nx, int ny,
                              const geometry& g, double z0, double z1) {
  if constexpr (D == 2) {
    (void)g, (void)z0, (void)z1;
    return landslide::quad_mesh(c, nx, ny);
  } else {
    return landslide::extruded_quad_mesh(c, z0, z1, nx, ny, g.cells_wide);
  }
}

template <int D>
scene build(model<D>& m, const geometry& g) {
  using bpcm::vec;
  const double beta = 30.0 * std::numbers::pi / 180.0;
  const double H = g.height, toe = H / std::tan(beta), plane = H / std::sin(beta);
  const vec<2> top(0, H), along(std::cos(beta), -std::sin(beta)),
      up(std::sin(beta), std::cos(beta));
  scene s;
  // The bed is rigid (fixed); its elastic constants only enter its (unused) stress update.
  bpcm::mohr_coulomb_softening::properties bed_p;
  bed_p.elastic = bpcm::elastic_moduli::from_young_poisson(g.young, 0.25);
  bed_p.cohesion = 1e12;
  bed_p.tension = 1e12;
  bed_p.friction_deg = 30;
  const bpcm::block_material<bpcm::mohr_coulomb_softening> bed_material{
      2500.0, bpcm::mohr_coulomb_softening::params(bed_p)};
  const double depth = 0.1 * H, cell = 0.1 * H;
  auto n = [cell](double l) { return std::max(1, static_cast<int>(std::round(l / cell))); };
  const double zlo = -0.25 * g.width, zhi = 1.25 * g.width;  // the bed is wider than the body
  const vec<2> base = top - depth * up;
  const auto slab = m.add_block(
      mesh_of<D>({base, vec<2>(toe, -depth), vec<2>(toe, 0), top}, n(plane), 1, g, zlo, zhi),
      bed_material, bed);
  const double run_out = toe + 3.0 * H;
  const auto floor = m.add_block(
      mesh_of<D>({vec<2>(toe, -depth), vec<2>(run_out, -depth), vec<2>(run_out, 0), vec<2>(toe, 0)},
                 n(run_out - toe), 1, g, zlo, zhi),
      bed_material, bed);
  m.fix_body(slab);
  m.fix_body(floor);
  s.first_free_node = m.blocks.nodes.size();

  // Slide body (§4.4): ρ 2500, ν 0.25, φ 30°, strain softening with tension cutoff.
  bpcm::mohr_coulomb_softening::properties p;
  p.elastic = bpcm::elastic_moduli::from_young_poisson(g.young, 0.25);
  p.cohesion = g.cohesion;
  p.tension = g.tension;
  p.friction_deg = 30.0;
  const vec<2> a = top + 0.05 * plane * along, b = a + g.length * along;
  s.body = m.add_block(mesh_of<D>({a, b, b + g.thickness * up, a + g.thickness * up}, g.cells_along,
                                  g.cells_across, g, 0.0, g.width),
                       {2500.0, bpcm::mohr_coulomb_softening::params(p),
                        g.dissipative ? landslide::element_damping_ratio : 0.0},
                       rock);
  // P1–P3: top surface nodes at the back, the middle and the front of the body.
  const auto& body = m.blocks.bodies[s.body];
  const char* names[] = {"P1", "P2", "P3"};
  for (int k = 0; k < 3; ++k) {
    const vec<2> target2 = a + g.thickness * up + (0.5 * k) * g.length * along;
    vec<D> target = vec<D>::Zero();
    target[0] = target2[0];
    target[1] = target2[1];
    bpcm::index best = body.first_node;
    for (auto i = body.first_node; i < body.first_node + body.node_count; ++i)
      if ((m.blocks.nodes.x[i] - target).norm() < (m.blocks.nodes.x[best] - target).norm())
        best = i;
    s.monitors.push_back({names[k], best});
  }

  const double e = g.dissipative ? landslide::rock_restitution : 1.0;
  bpcm::contact_material rock_c{g.young, 0.25, 30.0, g.tension, g.cohesion, e};
  bpcm::contact_material interface_c{g.young, 0.25, 15.0, 0.0, 0.0, e};
  m.set_contact(rock, rock, bpcm::brittle_mohr_coulomb::from(rock_c));
  m.set_contact(rock, bed, bpcm::brittle_mohr_coulomb::particle_block(rock_c, interface_c));
  m.set_contact(bed, bed, bpcm::brittle_mohr_coulomb::from(interface_c));
  m.generation_params.count = g.particles_per_block;
  // Verlet skin (speed only, model_settings): a quarter of the radius of a particle holding an
  // equal share of a slide-body element, the size of the particles replacement makes.
  const auto& slide = m.blocks.bodies[s.body];
  double volume = 0.0;
  for (auto e = slide.first_element; e < slide.first_element + slide.element_count; ++e)
    volume += m.blocks.elements.volume0[e];
  const double share = volume / static_cast<double>(slide.element_count * g.particles_per_block);
  const double ball = D == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
  m.settings.verlet_skin = 0.25 * std::pow(share / ball, 1.0 / D);
  vec<D> gravity = vec<D>::Zero();
  gravity[1] = -9.81;
  m.set_gravity(gravity);
  return s;
}

}  // namespace bedding
