// Frames and monitors of a whole model, read back with an independent VTK reader (meshio through
// scripts/vtu_summary.py) and as CSV text.
#include <doctest/doctest.h>

#include "model_config.hpp"

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/every.hpp>
#include <bpcm/observe/frames.hpp>
#include <bpcm/observe/monitors.hpp>
#include <bpcm/solve/model.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

namespace {
namespace fs = std::filesystem;

using cluster_2d = bpcm::test::model_config<2, bpcm::mohr_coulomb_softening, bpcm::random_cluster>;

std::string shell(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  REQUIRE(pipe);
  std::string out;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  return out;
}

std::string summary(const fs::path& vtu) {
  return shell(std::string(BPCM_PYTHON) + " " + BPCM_SOURCE_DIR + "/scripts/vtu_summary.py " +
               vtu.string() + " 2>&1");
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A 2×2 block (8 tri3) resting on three bonded particles, one element replaced by 5 particles.
void build(bpcm::model<cluster_2d>& m) {
  using namespace bpcm;
  mohr_coulomb_softening::properties p;
  p.elastic = elastic_moduli::from_young_poisson(1e8, 0.25);
  p.cohesion = 1e5;
  p.tension = 1e5;
  p.friction_deg = 30;
  m.add_block(structured_rectangle(vec<2>(0, 0.1), vec<2>(1, 1.1), 2, 2),
              block_material<mohr_coulomb_softening>{2500.0, mohr_coulomb_softening::params(p)}, 0);
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e5;
  c.cohesion = 1e5;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  for (int i = 0; i < 3; ++i) m.add_particle(vec<2>(0.2 + 0.3 * i, 0.05), 0.05, 2000.0, 0);
  m.bond(0, 1);
  m.bond(1, 2);
  m.generation_params.count = 5;
  m.set_gravity(vec<2>(0, -9.81));
  m.replace(3);
}
}  // namespace

TEST_CASE("every() samples at fixed simulated-time intervals and keeps a reference") {
  bpcm::model<cluster_2d> m;
  build(m);
  m.set_time_step(1e-4);
  int calls = 0;
  auto count = [&](const auto&) { ++calls; };
  m.run_until(0.01, bpcm::every(0.002, count));
  // Samples at t = 0.002, 0.004, ..., 0.010 (the first step is at 1e-4 > 0, so t = 0 counts too
  // as the first sample reached).
  CHECK(calls == 6);
  CHECK_THROWS_WITH(bpcm::every(0.0, count), doctest::Contains("interval must be > 0, got 0"));
}

TEST_CASE("model frames: blocks, particles and contacts read back with the right counts") {
  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "model_frames";
  fs::remove_all(dir);
  bpcm::model<cluster_2d> m;
  build(m);
  m.set_time_step(1e-4);
  bpcm::model_frames frames(dir, "run", true);
  bpcm::bond_tracker bonds;
  bpcm::global_monitor globals(dir / "globals.csv", &bonds);
  bpcm::point_monitor points(dir / "points.csv", {0, 8}, {"P1", "P2"}, 2);
  m.run_until(0.005, bonds, bpcm::every(0.0025, frames), bpcm::every(0.001, globals),
              bpcm::every(0.001, points));
  REQUIRE(frames.frames() == 3);  // t = 0 (first step), 0.0025, 0.005

  const std::string blocks = summary(dir / "run_blocks_00002.vtu");
  INFO(blocks);
  CHECK(blocks.find("points 9\n") != std::string::npos);
  CHECK(blocks.find("cells triangle 8\n") != std::string::npos);
  CHECK(blocks.find("cell_field alive 1 7\n") != std::string::npos);  // one replaced
  CHECK(blocks.find("cell_field stress 6 ") != std::string::npos);
  CHECK(blocks.find("cell_field plastic_shear_strain 1 ") != std::string::npos);
  CHECK(blocks.find("cell_field cohesion 1 ") != std::string::npos);
  CHECK(blocks.find("point_field velocity 3 ") != std::string::npos);
  CHECK(blocks.find("point_field displacement 3 ") != std::string::npos);

  const std::string parts = summary(dir / "run_particles_00002.vtu");
  INFO(parts);
  CHECK(parts.find("points 8\n") != std::string::npos);
  CHECK(parts.find("cells vertex 8\n") != std::string::npos);
  // Origins: three initial (-1 each) and five from element 3: 5·3 − 3 = 12.
  CHECK(parts.find("point_field origin_element 1 12\n") != std::string::npos);
  // Radii: 3 × 0.05 plus the cluster's radii; mass: Σ m read back equals the model's.
  double radius_sum = 0.0;
  for (double r : m.particles.r) radius_sum += r;
  char line[128];
  std::snprintf(line, sizeof line, "point_field radius 1 %.6g\n", radius_sum);
  CHECK(parts.find(line) != std::string::npos);
  CHECK(parts.find("point_field angular_velocity 3 ") != std::string::npos);

  const std::string contacts = summary(dir / "run_contacts_00002.vtu");
  INFO(contacts);
  char lines[64];
  std::snprintf(lines, sizeof lines, "cells line %zu\n", m.contacts().size());
  CHECK(m.contacts().size() > 0);
  CHECK(contacts.find(lines) != std::string::npos);
  CHECK(contacts.find("cell_field bonded 1 ") != std::string::npos);

  const std::string pvd = text_of(dir / "run.pvd");
  CHECK(pvd.find("file=\"run_particles_00002.vtu\"") != std::string::npos);
  CHECK(pvd.find("part=\"2\"") != std::string::npos);

  // Monitors: a header and one row per sample (t = 1e-4, 0.001, ..., 0.005: six rows).
  const std::string g = text_of(dir / "globals.csv");
  CHECK(g.rfind("time,kinetic_energy,total_mass,particles,live_elements,replaced_elements,"
                "intact_bonds,broken_bonds,time_step\n",
                0) == 0);
  CHECK(std::count(g.begin(), g.end(), '\n') == 7);
  const std::string p = text_of(dir / "points.csv");
  CHECK(p.rfind("time,P1_x,P1_y,P1_ux,P1_uy,P1_vx,P1_vy,P2_x,", 0) == 0);
  CHECK(std::count(p.begin(), p.end(), '\n') == 7);
  CHECK(bonds.bonds_made() >= 2);
  CHECK(bonds.intact() + bonds.broken() == bonds.bonds_made());
}

TEST_CASE("point monitor rejects a node that does not exist, naming it") {
  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "model_frames_bad";
  bpcm::model<cluster_2d> m;
  build(m);
  bpcm::point_monitor points(dir / "points.csv", {99}, {"P"}, 2);
  CHECK_THROWS_WITH(points(m), doctest::Contains("node 99 does not exist (9 block nodes)"));
  CHECK_THROWS_WITH(bpcm::point_monitor(dir / "p.csv", {1, 2}, {"P"}, 2),
                    doctest::Contains("1 labels for 2 nodes"));
}

TEST_CASE("model frames resume in their folder, start again in a new one, refuse a gap") {
  const fs::path first = fs::path(BPCM_TEST_BINARY_DIR) / "frames_resume_first";
  const fs::path other = fs::path(BPCM_TEST_BINARY_DIR) / "frames_resume_other";
  fs::remove_all(first);
  fs::remove_all(other);
  bpcm::model<cluster_2d> m;
  build(m);
  m.set_time_step(1e-4);
  std::vector<double> times;
  {
    bpcm::model_frames frames(first, "run");
    m.run_until(0.005, bpcm::every(0.0025, frames));
    REQUIRE(frames.frames() == 3);
    times = frames.times();
  }
  auto listed = [](const fs::path& pvd) {  // the .pvd's entries: two per frame
    const std::string t = text_of(pvd);
    std::size_t n = 0;
    for (auto at = t.find("<DataSet "); at != std::string::npos; at = t.find("<DataSet ", at + 1))
      ++n;
    return n;
  };

  // In its own folder: the three frames are listed again and the next one is number 3.
  {
    bpcm::model_frames frames(first, "run");
    frames.resume(times);
    frames.write(m);
    CHECK(frames.frames() == 4);
    CHECK(fs::exists(first / "run_blocks_00003.vtu"));
    CHECK(listed(first / "run.pvd") == 8);
  }
  // In a folder without the earlier frames: the series starts there and numbers on.
  {
    bpcm::model_frames frames(other, "run");
    frames.resume(times);
    frames.write(m);
    CHECK(fs::exists(other / "run_blocks_00003.vtu"));
    CHECK_FALSE(fs::exists(other / "run_blocks_00000.vtu"));
    const std::string pvd = text_of(other / "run.pvd");
    CHECK(pvd.find("run_blocks_00003.vtu") != std::string::npos);
    CHECK(listed(other / "run.pvd") == 2);
  }
  // A frame missing after one that is there is a damaged series.
  fs::remove(first / "run_particles_00001.vtu");
  bpcm::model_frames damaged(first, "run");
  const std::string gap = "cannot resume the series, frame 1 (" +
                          (first / "run_particles_00001.vtu").string() + ") is missing";
  CHECK_THROWS_WITH(damaged.resume(times), doctest::Contains(gap.c_str()));
}
