// The Gmsh scene builder (examples/scenes/gmsh_scene.hpp, docs/examples/gmsh_slope.md) on the
// tiny slope of tests/data/slope_groups.geo: bodies, the fixed bed, materials, the packed soil
// inside its region without overlaps, the monitors; a 3D box packed as soil; and the errors of
// a bad group, a missing material and a bad materials file, each naming the file and the group.
#include <doctest/doctest.h>

#include <bpcm/io.hpp>
#include <bpcm/observe/monitors.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "scenes/gmsh_scene.hpp"

namespace gmsh_scene_test {

const std::string data = BPCM_TEST_DATA_DIR;

const char* const materials_text = R"(# two materials
[granite]
density = 2600
young = 10e9
poisson = 0.25
cohesion = 2e6
tension = 1e6
friction = 40
interface_friction = 25

[sand]   # the soil
density = 1900
young = 0.05e9
cohesion = 5e3
tension = 4e3
friction = 22
radius_min = 0.05
radius_max = 0.08
porosity = 0.25
)";

gmsh_scene::materials mats() {
  std::istringstream in(materials_text);
  return gmsh_scene::read_materials(in, "test.materials");
}

}  // namespace gmsh_scene_test

TEST_CASE("gmsh scene: the tiny slope's bodies, bed, materials, soil and monitors") {
  using namespace gmsh_scene_test;
  const std::string file = data + "/slope_groups.msh";
  const auto g = bpcm::read_gmsh<2>(file);
  gmsh_scene::model<2> m(1);
  const gmsh_scene::scene s = gmsh_scene::build(m, g, file, mats());

  // One bed body, fixed in every node, then one rock body, free.
  REQUIRE(s.bed_bodies.size() == 1);
  REQUIRE(s.rock_bodies.size() == 1);
  CHECK(m.blocks.bodies.size() == 2);
  const auto& bed = m.blocks.bodies[s.bed_bodies[0]];
  CHECK(bed.first_node == 0);
  CHECK(s.first_free_node == bed.node_count);
  for (bpcm::index n = 0; n < bed.node_count; ++n) CHECK(m.blocks.nodes.fully_fixed(n));
  const auto& rock = m.blocks.bodies[s.rock_bodies[0].body];
  for (bpcm::index n = rock.first_node; n < rock.first_node + rock.node_count; ++n)
    CHECK_FALSE(m.blocks.nodes.is_fixed(n, 0));
  // The rock body is the 1 m square: its elements' area.
  double area = 0.0;
  for (auto e = rock.first_element; e < rock.first_element + rock.element_count; ++e)
    area += m.blocks.elements.volume0[e];
  CHECK(area == doctest::Approx(1.0).epsilon(1e-12));

  // Materials: granite for both blocks (one contact material), sand for the particles.
  CHECK(s.rock_bodies[0].material == "granite");
  CHECK(rock.material.density == 2600.0);
  CHECK(rock.material.law.input.cohesion == 2e6);
  CHECK(bed.material.law.input.cohesion > 1e11);  // the bed never fails
  CHECK(m.body_contact_material(s.bed_bodies[0]) == m.body_contact_material(s.rock_bodies[0].body));
  REQUIRE(s.contact_materials.size() == 2);
  CHECK(s.contact_materials[0] == "block:granite");
  CHECK(s.contact_materials[1] == "soil:sand");

  // Soil: inside the 2 m x 1 m region (x in [2, 4], y in [1, 2]), no overlaps beyond the
  // packing's tolerance, the radii about the range, the sand's density, bonded.
  REQUIRE(s.soil_particles > 50);
  CHECK(m.particles.size() == s.soil_particles);
  const double tolerance = 1e-2 * s.mean_radius;  // the packing's bound, pack_region
  double solid = 0.0;
  for (bpcm::index i = 0; i < m.particles.size(); ++i) {
    const auto& x = m.particles.x[i];
    const double r = m.particles.r[i];
    CHECK(x.x() - r >= 2.0 - tolerance);
    CHECK(x.x() + r <= 4.0 + tolerance);
    CHECK(x.y() - r >= 1.0 - tolerance);
    CHECK(x.y() + r <= 2.0 + tolerance);
    CHECK(r > 0.04);
    CHECK(r < 0.1);
    CHECK(m.particles.m[i] == doctest::Approx(1900.0 * std::numbers::pi * r * r));
    solid += std::numbers::pi * r * r;
    for (bpcm::index j = i + 1; j < m.particles.size(); ++j)
      CHECK((m.particles.x[j] - x).norm() >= r + m.particles.r[j] - tolerance);
  }
  CHECK(1.0 - solid / 2.0 == doctest::Approx(0.25).epsilon(1e-9));
  CHECK(s.bonds > static_cast<std::size_t>(s.soil_particles));

  // Monitors: R sits on a node of the rock (the embedded point), S follows the particle nearest
  // to (3, 1.5).
  REQUIRE(s.monitors.size() == 2);
  CHECK(s.monitors[0].label == "R");
  CHECK_FALSE(s.monitors[0].particle);
  CHECK(s.monitors[0].node >= rock.first_node);
  CHECK((m.blocks.nodes.x[s.monitors[0].node] - bpcm::vec<2>(1.0, 1.5)).norm() < 1e-12);
  CHECK(s.monitors[1].label == "S");
  REQUIRE(s.monitors[1].particle);
  bpcm::index nearest = 0;
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    if ((m.particles.x[i] - bpcm::vec<2>(3.0, 1.5)).norm() <
        (m.particles.x[nearest] - bpcm::vec<2>(3.0, 1.5)).norm())
      nearest = i;
  CHECK(s.monitors[1].node == nearest);

  // A point monitor of a particle writes its position, displacement and velocity.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "gmsh_scene";
  fs::create_directories(dir);
  m.particles.x[nearest] += bpcm::vec<2>(0.25, 0.0);
  {
    auto monitor = bpcm::point_monitor::following(
        dir / "points.csv", {bpcm::monitor_target::particle(nearest)}, {"S"}, 2);
    monitor(m);
  }
  std::ifstream csv(dir / "points.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  CHECK(header == "time,S_x,S_y,S_ux,S_uy,S_vx,S_vy");
  std::istringstream values(row);
  std::string cell;
  for (int k = 0; k < 4; ++k) std::getline(values, cell, ',');
  CHECK(std::stod(cell) == doctest::Approx(0.25));
}

TEST_CASE("gmsh scene: a 3D box of tet4 packed as soil (one template for both dimensions)") {
  using namespace gmsh_scene_test;
  const std::string file = data + "/box.msh";
  auto g = bpcm::read_gmsh<3>(file);
  // box.geo's volume is named "block" and its faces "bottom" and "top": renamed here to the
  // convention, the faces dropped.
  for (auto& p : g.physical_names)
    if (p.name == "block") p.name = "soil:sand";
  std::erase_if(g.physical_names, [](const auto& p) { return p.dim == 2; });
  g.groups.clear();
  std::istringstream in(std::string(materials_text) + "\n[coarse]\ndensity = 2000\nyoung = 1e8\n" +
                        "radius_min = 0.06\nradius_max = 0.08\nporosity = 0.6\n");
  for (auto& p : g.physical_names)
    if (p.name == "soil:sand") p.name = "soil:coarse";
  gmsh_scene::model<3> m(1);
  const auto s = gmsh_scene::build(m, g, file, gmsh_scene::read_materials(in, "test.materials"));
  CHECK(m.blocks.bodies.empty());
  REQUIRE(s.soil_particles > 40);
  const double tolerance = 1e-2 * s.mean_radius;  // the packing's bound, pack_region
  for (bpcm::index i = 0; i < m.particles.size(); ++i) {
    const auto& x = m.particles.x[i];
    const double r = m.particles.r[i];
    CHECK(x.minCoeff() - r >= -tolerance);
    CHECK(x.x() + r <= 1.0 + tolerance);
    CHECK(x.y() + r <= 0.5 + tolerance);
    CHECK(x.z() + r <= 0.4 + tolerance);
  }
}

TEST_CASE("gmsh scene: a bad group, a missing material and a bad materials file fail first") {
  using namespace gmsh_scene_test;
  const std::string file = data + "/slope_groups.msh";
  const auto good = bpcm::read_gmsh<2>(file);
  auto build = [&](const bpcm::gmsh_mesh<2>& g, const gmsh_scene::materials& x) {
    gmsh_scene::model<2> m(1);
    gmsh_scene::build(m, g, file, x);
  };
  auto renamed = [&](const std::string& from, const std::string& to) {
    auto g = good;
    for (auto& p : g.physical_names)
      if (p.name == from) p.name = to;
    return g;
  };
  CHECK_THROWS_WITH(build(renamed("rock:granite", "rok:granite"), mats()),
                    doctest::Contains(("bpcm: " + file +
                                       ": physical group 'rok:granite' (dimension 2) does not "
                                       "follow the naming convention")
                                          .c_str()));
  CHECK_THROWS_WITH(build(renamed("soil:sand", "soil"), mats()),
                    doctest::Contains("physical group 'soil' needs a name after the colon"));
  CHECK_THROWS_WITH(build(renamed("soil:sand", "soil:"), mats()),
                    doctest::Contains(": physical group 'soil:' needs a name after the colon"));
  CHECK_THROWS_WITH(build(renamed("rock:granite", "monitor:R2"), mats()),
                    doctest::Contains("physical group 'monitor:R2' (dimension 2) does not follow"));
  CHECK_THROWS_WITH(build(renamed("monitor:S", "monitor"), mats()),
                    doctest::Contains("physical group 'monitor' needs a name after the colon"));
  CHECK_THROWS_WITH(build(renamed("soil:sand", "soil:clay"), mats()),
                    doctest::Contains(("bpcm: " + file +
                                       ": physical group 'soil:clay' needs the material 'clay', "
                                       "which test.materials does not define (it defines granite, "
                                       "sand)")
                                          .c_str()));
  // A soil material without radii, named with its line and the group that uses it.
  std::istringstream no_radii(
      "[granite]\ndensity = 2600\nyoung = 1e10\n[sand]\ndensity = 1900\n"
      "young = 5e7\n");
  CHECK_THROWS_WITH(build(good, gmsh_scene::read_materials(no_radii, "test.materials")),
                    doctest::Contains("test.materials: [sand] (line 4, used by 'soil:sand'): a "
                                      "soil material needs 0 < radius_min <= radius_max"));
  // Radii in millimetres: too many particles, before any packing.
  std::istringstream tiny(std::string(materials_text) + "[grain]\ndensity = 1900\nyoung = 5e7\n" +
                          "radius_min = 0.0001\nradius_max = 0.0002\n");
  CHECK_THROWS_WITH(
      build(renamed("soil:sand", "soil:grain"), gmsh_scene::read_materials(tiny, "test.materials")),
      doctest::Contains("physical group 'soil:grain': radii 1e-04–2e-04 m make 21826964 particles, "
                        "more than the limit of 300000"));
  // The materials file: an unknown key and a bad number, with the line.
  std::istringstream typo("[granite]\ndensty = 2600\n");
  CHECK_THROWS_WITH(gmsh_scene::read_materials(typo, "test.materials"),
                    doctest::Contains("bpcm: test.materials:2: unknown key 'densty'"));
  std::istringstream bad("[granite]\ndensity = 2.6e3kg\n");
  CHECK_THROWS_WITH(gmsh_scene::read_materials(bad, "test.materials"),
                    doctest::Contains("bpcm: test.materials:2: density needs a number, got "
                                      "'2.6e3kg'"));
  CHECK_THROWS_WITH(gmsh_scene::read_materials("no_such.materials"),
                    doctest::Contains("materials file no_such.materials: cannot open"));
}
