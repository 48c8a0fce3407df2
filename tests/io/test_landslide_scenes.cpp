// Short runs of the two landslide scenes (examples/paper/rsa_slope,
// examples/paper/bedding_slope): mass kept through replacements to round-off, no NaN, particles
// generated in the bedding slope, frames that an independent VTK reader (meshio) reads with the
// right counts, and a bit-identical repeat with the same seed.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "scenes/bedding_scene.hpp"
#include "scenes/rsa_scene.hpp"

namespace {
namespace fs = std::filesystem;

std::string read_back(const fs::path& vtu) {
  const std::string command = std::string(BPCM_PYTHON) + " " + BPCM_SOURCE_DIR +
                              "/scripts/vtu_summary.py " + vtu.string() + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  REQUIRE(pipe);
  std::string out;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  return out;
}

bool has(const std::string& text, const std::string& line) {
  return text.find(line + "\n") != std::string::npos;
}

/// Positions and velocities of every block node and particle, byte for byte.
template <class Model>
std::string fingerprint(const Model& m) {
  std::string bytes;
  auto put = [&](const auto& v) {
    bytes.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * v.size());
  };
  for (std::size_t i = 0; i < m.blocks.nodes.x.size(); ++i) {
    put(m.blocks.nodes.x[i]);
    put(m.blocks.nodes.v[i]);
  }
  for (std::size_t i = 0; i < m.particles.x.size(); ++i) {
    put(m.particles.x[i]);
    put(m.particles.v[i]);
  }
  return bytes;
}

template <class Model>
bool all_finite(const Model& m) {
  for (const auto& x : m.blocks.nodes.x)
    if (!x.allFinite()) return false;
  for (const auto& x : m.particles.x)
    if (!x.allFinite()) return false;
  for (const auto& s : m.blocks.elements.stress)
    if (!s.allFinite()) return false;
  return true;
}

/// The small bedding case without contact and element damping: its elements then fail on the
/// plane within the first second (docs/coupling.md, "Element damping"), which is what these
/// tests need, a scene with replacements early.
bedding::geometry tiny_bedding() {
  bedding::geometry g = bedding::small();
  g.particles_per_block = 6;
  g.dissipative = false;
  return g;
}

std::string run_bedding(double t_end, int substeps = 1) {
  bedding::model<2> m(7);
  bedding::build<2>(m, tiny_bedding());
  m.settings.node_substeps = substeps;
  m.use_stable_time_step();
  m.settle(0.05);
  m.run_until(t_end);
  CHECK(m.replacements.size() > 0);
  return fingerprint(m);
}
}  // namespace

TEST_CASE("bedding slope: the body breaks into particles, mass is kept, frames read back") {
  bedding::model<2> m(7);
  const bedding::scene s = bedding::build<2>(m, tiny_bedding());
  const double mass0 = m.total_mass();
  m.use_stable_time_step();
  m.settle(0.05);
  m.run_until(1.2);
  INFO("replaced ", m.replacements.size(), " particles ", m.particles.size());
  CHECK(m.replacements.size() > 0);
  CHECK(m.particles.size() == 6 * static_cast<bpcm::index>(m.replacements.size()));
  CHECK(all_finite(m));
  CHECK(std::abs(m.total_mass() / mass0 - 1.0) < 1e-13);
  // Every generated particle came from an element of the slide body.
  const auto& body = m.blocks.bodies[s.body];
  for (auto e : m.particle_origin) {
    CHECK(e >= body.first_element);
    CHECK(e < body.first_element + body.element_count);
  }

  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "bedding_frames";
  fs::remove_all(dir);
  bpcm::model_frames frames(dir, "bedding", true);
  frames(m);
  const std::string blocks = read_back(dir / "bedding_blocks_00000.vtu");
  INFO(blocks);
  CHECK(has(blocks, "points " + std::to_string(m.blocks.nodes.size())));
  CHECK(has(blocks, "cells triangle " + std::to_string(m.blocks.elements.size())));
  CHECK(has(blocks, "cell_field alive 1 " + std::to_string(m.live_elements())));
  const std::string parts = read_back(dir / "bedding_particles_00000.vtu");
  INFO(parts);
  CHECK(has(parts, "points " + std::to_string(m.particles.size())));
  CHECK(has(parts, "cells vertex " + std::to_string(m.particles.size())));
  const std::string contacts = read_back(dir / "bedding_contacts_00000.vtu");
  CHECK(has(contacts, "cells line " + std::to_string(m.contacts().size())));
}

TEST_CASE("bedding slope: a repeat with the same seed is bit-identical") {
  const std::string a = run_bedding(0.9), b = run_bedding(0.9);
  CHECK(a.size() > 0);
  CHECK(a == b);
  // The same with the block nodes taking four substeps per particle step.
  const std::string c = run_bedding(0.9, 4), d = run_bedding(0.9, 4);
  CHECK(c == d);
  CHECK(c != a);
}

TEST_CASE("rsa slope: bonded soil and rock blocks, mass kept, repeat bit-identical") {
  rsa::geometry g = rsa::small();
  g.particles = 200;
  g.blocks = 1;
  g.porosity = 0.3;  // what 200 discs in this thin layer reach quickly
  auto run = [&](double t_end, int substeps) {
    rsa::model m(g.seed);
    const rsa::scene s = rsa::build(m, g);
    m.settings.node_substeps = substeps;
    REQUIRE(s.rock_bodies.size() == 1);
    REQUIRE(s.monitors.size() == 1);
    CHECK(m.particles.size() == 200);
    CHECK(s.bonds > 100);  // a bonded packing: most neighbours touch
    const double mass0 = m.total_mass();
    m.use_stable_time_step();
    m.run_until(t_end);
    CHECK(m.last_step_substeps() == substeps);
    CHECK(all_finite(m));
    CHECK(m.total_mass() == mass0);  // nothing is replaced: the same sum, exactly
    // The soil moves down the slope under gravity.
    double dy = 0.0;
    for (bpcm::index i = 0; i < m.particles.size(); ++i)
      dy += m.particles.x[i].y() - m.particle_x0[i].y();
    CHECK(dy < 0.0);
    return fingerprint(m);
  };
  const std::string a = run(0.05, 1), b = run(0.05, 1);
  CHECK(a == b);
  // With the rock nodes taking four substeps per particle step (model_settings::node_substeps).
  const std::string c = run(0.05, 4), d = run(0.05, 4);
  CHECK(c == d);
}
