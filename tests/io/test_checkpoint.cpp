#include <doctest/doctest.h>

#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/checkpoint_every.hpp>
#include <bpcm/solve/model.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <span>

using namespace bpcm;

namespace {
struct breaking_2d {
  static constexpr int dim = 2;
  using element = tri3;
  using block_law = mohr_coulomb_softening;
  using contact_law = brittle_mohr_coulomb;
  using generation = single_particle;
};

// A weak block stretched and spun, so that elements fail in tension and are replaced during the
// run, next to a bonded chain of particles pulled apart so that its bonds break.
model<breaking_2d> breaking_scene() {
  model<breaking_2d> m(7);
  mohr_coulomb_softening::properties p;
  p.elastic = elastic_moduli::from_young_poisson(1e8, 0.25);
  p.cohesion = 2e5;
  p.tension = 1e5;
  p.friction_deg = 30;
  p.ultimate_tensile_strain = 1e-4;
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 4, 4),
              {2500.0, mohr_coulomb_softening::params(p)}, 0);
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e6;
  c.cohesion = 1e6;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  // Two bonded pairs, each pulled apart at its own speed by a prescribed particle.
  for (int pair = 0; pair < 2; ++pair) {
    const bpcm::index a = m.add_particle(vec<2>(0.0, 2.0 + 0.5 * pair), 0.1, 2500.0, 0);
    const bpcm::index b = m.add_particle(vec<2>(0.2, 2.0 + 0.5 * pair), 0.1, 2500.0, 0);
    m.bond(a, b);
    m.particles.prescribe(a, vec<2>::Zero());
    m.particles.prescribe(b, vec<2>(0.05 * (1 + pair), 0.0));
  }
  // The block is stretched between a fixed left edge and a right edge pulled at 0.04 m/s.
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    const vec<2>& x = m.blocks.nodes.x[i];
    if (x[0] < 1e-9) m.blocks.nodes.prescribe(i, vec<2>::Zero());
    if (x[0] > 1 - 1e-9) m.blocks.nodes.prescribe(i, vec<2>(0.04, 0.0));
  }
  m.set_gravity(vec<2>(0, -9.81));
  m.use_stable_time_step();
  return m;
}

std::vector<contact_key> intact_bonds(const model<breaking_2d>& m) {
  std::vector<contact_key> keys;
  const auto& h = m.history();
  for (bpcm::index i = 0; i < h.size(); ++i)
    if (brittle_mohr_coulomb::intact<2>(h.state(i))) keys.push_back(h.keys()[i]);
  return keys;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(V)) != 0) return false;
  return true;
}

std::filesystem::path scratch(const char* name) {
  const auto dir = std::filesystem::path(BPCM_TEST_BINARY_DIR) / "checkpoint_tests";
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST_CASE("N steps, checkpoint, restart, N steps is bit for bit 2N steps, through breaking") {
  // N lies between the first and the last replacement of the scene's first 300 steps, so that
  // both halves replace elements.
  int first = -1, last = -1;
  {
    model<breaking_2d> probe = breaking_scene();
    for (int s = 1; s <= 300; ++s) {
      const auto before = probe.replacements.size();
      probe.step();
      if (probe.replacements.size() > before) {
        if (first < 0) first = s;
        last = s;
      }
    }
  }
  REQUIRE(first > 0);
  REQUIRE(last > first);
  const int n = (first + last) / 2;
  model<breaking_2d> a = breaking_scene();
  for (int s = 0; s < n; ++s) a.step();
  const auto replaced_at_n = a.replacements.size();
  const std::vector<contact_key> bonds_at_n = intact_bonds(a);
  const auto path = scratch("restart.bpcm");
  write_checkpoint(a, path);
  for (int s = 0; s < n; ++s) a.step();
  int broken = 0;  // bonds intact at step N that are broken (or gone) at 2N
  for (const contact_key& k : bonds_at_n) {
    const auto* s = a.history().find(k);
    if (!s || !brittle_mohr_coulomb::intact<2>(*s)) ++broken;
  }
  INFO("replacements ", replaced_at_n, " -> ", a.replacements.size(), ", bonds intact at N ",
       bonds_at_n.size(), ", broken since ", broken);
  // The second half must itself contain replacement and bond breaking.
  CHECK(replaced_at_n > 0);
  CHECK(a.replacements.size() > replaced_at_n);
  CHECK(broken > 0);

  model<breaking_2d> b;  // an empty model of the same configuration
  read_checkpoint(b, path);
  CHECK(b.step_count == n);
  for (int s = 0; s < n; ++s) b.step();
  CHECK(b.step_count == a.step_count);
  CHECK(std::memcmp(&a.time, &b.time, sizeof(double)) == 0);
  CHECK(same_bits(a.blocks.nodes.x, b.blocks.nodes.x));
  CHECK(same_bits(a.blocks.nodes.v, b.blocks.nodes.v));
  CHECK(same_bits(a.blocks.nodes.m, b.blocks.nodes.m));
  CHECK(same_bits(a.blocks.elements.stress, b.blocks.elements.stress));
  CHECK(same_bits(a.blocks.elements.alive, b.blocks.elements.alive));
  CHECK(same_bits(a.particles.x, b.particles.x));
  CHECK(same_bits(a.particles.v, b.particles.v));
  CHECK(same_bits(a.particles.w, b.particles.w));
  CHECK(same_bits(a.particles.q, b.particles.q));
  CHECK(a.replacements.size() == b.replacements.size());
  CHECK(a.rng() == b.rng());
  const auto& ha = a.history();
  const auto& hb = b.history();
  REQUIRE(ha.size() == hb.size());
  for (bpcm::index i = 0; i < ha.size(); ++i) {
    CHECK(ha.keys()[i] == hb.keys()[i]);
    CHECK(ha.state(i).fn == hb.state(i).fn);
    CHECK(ha.state(i).tensile == hb.state(i).tensile);
    CHECK((ha.state(i).fs.array() == hb.state(i).fs.array()).all());
  }
  // Restoring over a model that already holds a scene replaces it entirely.
  model<breaking_2d> c = breaking_scene();
  for (int s = 0; s < 10; ++s) c.step();
  read_checkpoint(c, path);
  for (int s = 0; s < n; ++s) c.step();
  CHECK(same_bits(a.particles.x, c.particles.x));
  CHECK(same_bits(a.blocks.nodes.x, c.blocks.nodes.x));
}

TEST_CASE(
    "periodic checkpoints during run_until follow the clock and replace the file atomically") {
  model<breaking_2d> m = breaking_scene();
  m.set_time_step(0.5 * m.time_step());  // a fixed step, so the schedule is easy to state
  const double dt = m.time_step();
  const auto dir = scratch("periodic").parent_path() / "periodic";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  checkpoint_every every(40 * dt, dir, "checkpoint", true);
  checkpoint_every latest(40 * dt, dir);
  m.run_until(130 * dt, every, latest);
  CHECK(every.written.size() == 3);  // at 40, 80 and 120 steps
  CHECK(every.written.front().filename() == "checkpoint_40.bpcm");
  CHECK(std::filesystem::exists(dir / "checkpoint.bpcm"));
  CHECK(!std::filesystem::exists(dir / "checkpoint.bpcm.tmp"));
  model<breaking_2d> r;
  read_checkpoint(r, dir / "checkpoint.bpcm");
  CHECK(r.step_count == 120);
  CHECK_THROWS_WITH(checkpoint_every(0.0, dir),
                    "bpcm: checkpoint_every: interval must be > 0 s, got 0");
}

TEST_CASE(
    "truncated, corrupted, foreign and wrong-version checkpoints are rejected with the byte") {
  model<breaking_2d> m = breaking_scene();
  for (int s = 0; s < 20; ++s) m.step();
  const std::vector<unsigned char> good = checkpoint_bytes(m);
  const std::size_t payload = good.size() - 40;
  model<breaking_2d> target;
  auto restore = [&](std::vector<unsigned char> bytes) {
    restore_checkpoint(target, bytes, "ck.bpcm");
  };
  CHECK_NOTHROW(restore(good));
  CHECK(target.step_count == 20);

  std::vector<unsigned char> bytes(good.begin(), good.begin() + 20);
  CHECK_THROWS_WITH(restore(bytes),
                    "bpcm: ck.bpcm: byte 20: truncated: 20 bytes, a checkpoint "
                    "has at least 40");
  bytes.assign(good.begin(), good.end() - 100);
  const std::string truncated =
      "ck.bpcm: byte " + std::to_string(good.size() - 100) + ": truncated: the payload has";
  CHECK_THROWS_WITH(restore(bytes), doctest::Contains(truncated.c_str()));
  bytes = good;
  bytes[0] = 'X';
  CHECK_THROWS_WITH(restore(bytes),
                    "bpcm: ck.bpcm: byte 0: not a bpcm checkpoint (no BPCMCKPT magic)");
  bytes = good;
  bytes[8] = static_cast<unsigned char>(checkpoint_version + 1);
  const std::string newer = "bpcm: ck.bpcm: byte 8: checkpoint format version " +
                            std::to_string(checkpoint_version + 1) + ", this build reads version " +
                            std::to_string(checkpoint_version);
  CHECK_THROWS_WITH(restore(bytes), newer.c_str());
  // A file of the previous format (9: the fields written one by one, in another order) is
  // refused by its version before anything of its payload is read.
  bytes = good;
  const std::uint32_t previous = 9;
  std::memcpy(bytes.data() + 8, &previous, sizeof previous);
  CHECK_THROWS_WITH(restore(bytes),
                    "bpcm: ck.bpcm: byte 8: checkpoint format version 9, this build reads "
                    "version 10");
  {
    const auto old_file = scratch("version9.bpcm");
    std::ofstream(old_file, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
    CHECK_THROWS_WITH(
        read_checkpoint_extras(old_file),
        doctest::Contains("checkpoint format version 9, this build reads version 10"));
  }
  bytes = good;
  bytes[12] = 3;
  CHECK_THROWS_WITH(restore(bytes),
                    doctest::Contains("byte 12: a 3D checkpoint cannot restore a 2D model"));
  bytes = good;
  bytes[17] ^= 0x40;
  CHECK_THROWS_WITH(restore(bytes),
                    doctest::Contains("byte 16: written by a model of another configuration"));
  bytes = good;
  bytes[32 + payload / 2] ^= 0x01;  // one flipped bit in the middle of the payload
  const std::string corrupted = "bpcm: ck.bpcm: byte " + std::to_string(32 + payload) +
                                ": checksum mismatch (the file is "
                                "corrupted)";
  CHECK_THROWS_WITH(restore(bytes), corrupted.c_str());
  bytes = good;
  bytes.push_back(0);
  CHECK_THROWS_WITH(restore(bytes), doctest::Contains("1 bytes after the end of the checkpoint"));
  // A payload that passes the checksum but does not hold together names the byte where the
  // field it is about starts: here a NaN node position, after the extras count (8 bytes) and
  // the bodies (a count and one body).
  {
    bytes = good;
    const std::size_t nodes_at = 32 + 8 + 8 + sizeof(block_body<mohr_coulomb_softening>);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::memcpy(bytes.data() + nodes_at + 8, &nan, sizeof nan);
    const std::uint64_t sum =
        detail::fnv1a(std::span<const unsigned char>(bytes.data(), 32 + payload));
    std::memcpy(bytes.data() + 32 + payload, &sum, sizeof sum);
    const std::string message = "bpcm: ck.bpcm: byte " + std::to_string(nodes_at) +
                                ": block node 0 has a non-finite position, velocity or mass";
    CHECK_THROWS_WITH(restore(bytes), message.c_str());
  }
  // The failed restores left the last good state in place.
  CHECK(target.step_count == 20);
  // A file that does not exist.
  CHECK_THROWS_WITH(read_checkpoint(target, scratch("missing.bpcm")),
                    doctest::Contains("missing.bpcm: cannot open for reading"));
}

TEST_CASE("a checkpoint carries the run's extras: observers' cursors saved and read back") {
  model<breaking_2d> m = breaking_scene();
  for (int s = 0; s < 10; ++s) m.step();
  checkpoint_extras extras;
  extras.put("mass_initial", 2.5);
  extras.put("frame_times", std::vector<double>{0.0, 0.125, 0.25});
  extras.put("bonds_ever", intact_bonds(m));
  extras.put("note", std::string("rsa_slope"));
  extras.put("mass_initial", 3.5);  // a name put again replaces its record
  const auto path = scratch("extras.bpcm");
  write_checkpoint(m, path, &extras);

  model<breaking_2d> r;
  checkpoint_extras back;
  read_checkpoint(r, path, &back);
  CHECK(r.step_count == 10);
  CHECK(back.records().size() == 4);
  CHECK(back.get<double>("mass_initial") == 3.5);
  CHECK(back.get_all<double>("frame_times") == std::vector<double>{0.0, 0.125, 0.25});
  CHECK(back.get_all<contact_key>("bonds_ever") == intact_bonds(m));
  CHECK(back.get_text("note") == "rsa_slope");
  CHECK(back.has("note"));
  CHECK_FALSE(back.has("frames"));
  const std::string missing = path.string() + ": the checkpoint has no record 'frames'";
  CHECK_THROWS_WITH(back.get<double>("frames"), doctest::Contains(missing.c_str()));
  CHECK_THROWS_WITH(back.get<double>("frame_times"),
                    doctest::Contains("record 'frame_times' holds 3 values, expected 1"));
  CHECK_THROWS_WITH(back.get_all<std::uint64_t>("note"),
                    doctest::Contains("record 'note' holds 9 bytes, not a whole number of 8-byte"));
  // The extras alone, without a model (what a program reads before it builds its scene); the
  // file is still checked: a flipped byte in the model's part is a checksum mismatch.
  const checkpoint_extras alone = read_checkpoint_extras(path);
  CHECK(alone.records() == back.records());
  CHECK(alone.source == path.string());
  {
    std::vector<char> bytes;
    {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    bytes[bytes.size() - 20] ^= 1;
    const auto flipped = scratch("extras_flipped.bpcm");
    std::ofstream(flipped, std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
    CHECK_THROWS_WITH(read_checkpoint_extras(flipped),
                      doctest::Contains("checksum mismatch (the file is corrupted)"));
  }
  CHECK_THROWS_WITH(read_checkpoint_extras(scratch("missing.bpcm")),
                    doctest::Contains("missing.bpcm: cannot open for reading"));
  // Without an extras target the records are skipped; a checkpoint without extras has none.
  CHECK_NOTHROW(read_checkpoint(r, path));
  write_checkpoint(m, path);
  read_checkpoint(r, path, &back);
  CHECK(back.records().empty());
}
