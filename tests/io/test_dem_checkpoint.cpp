// The checkpoint of a DEM system (io/dem_checkpoint.hpp): a run written, read back and continued
// is the run that never stopped, bit for bit (positions, velocities, spins, contact states and
// the reactions on the blocks); a bad file is refused with an error that names the file and the
// byte, and leaves the system it was read into as it was.
#include <doctest/doctest.h>

#include <algorithm>
#include <bpcm/detect/pocm.hpp>
#include <bpcm/io/dem_checkpoint.hpp>
#include <bpcm/law/brittle_mohr_coulomb.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/mesh/structured.hpp>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

using namespace bpcm;

namespace dem_checkpoint_test {

using column_system = dem_system<2, brittle_mohr_coulomb, local_damping, pocm>;
using chute_system = dem_system<3, linear_spring_dashpot, no_damping, pocm>;

/// A bonded 12 × 8 column of discs thrown at a fixed floor block, with local damping: bonds
/// break at the impact, discs roll on the floor.
column_system column() {
  column_system sys(local_damping(0.1));
  const double r = 0.05, a = 2.0 * r;
  contact_material rock;
  rock.young = 5e7;
  rock.poisson = 0.25;
  rock.friction_deg = 30.0;
  rock.tensile = 2e4;
  rock.cohesion = 4e4;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 12; ++i) {
      const bpcm::index p = sys.particles.add(vec<2>(a * i - 0.6, r + 0.002 + a * j), r, 2500.0);
      sys.particles.v[p] = vec<2>(1.0, -4.0);
    }
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(rock));
  rock.tensile = rock.cohesion = 0.0;
  sys.set_contact(0, 1, brittle_mohr_coulomb::from(rock));
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 12; ++i) {
      if (i + 1 < 12) sys.bond(j * 12 + i, j * 12 + i + 1);
      if (j + 1 < 8) sys.bond(j * 12 + i, (j + 1) * 12 + i);
    }
  sys.add_block(structured_rectangle({-2.0, -0.5}, {2.0, 0.0}, 8, 1), 1);
  sys.gravity = vec<2>(0.0, -9.81);
  sys.skin = verlet_skin<2>(0.01);
  sys.use_stable_time_step();
  return sys;
}

/// A periodic layer of 8 × 6 × 4 spheres on a frozen bottom row under tilted gravity.
chute_system chute() {
  chute_system sys;
  sys.set_contact(0, 0, linear_spring_dashpot::params(2.0e5, 2.0 / 7.0 * 2.0e5, 50.0, 0.0, 0.5));
  const double a = 0.98;
  sys.box.set_axis(0, 0.0, 8 * a);
  sys.box.set_axis(1, 0.0, 6 * a);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 8; ++i) {
        const bpcm::index p = sys.particles.add(vec<3>(a * i, a * j, a * k), 0.5, 1.9099);
        sys.particles.v[p] = vec<3>(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng));
        if (k == 0) sys.freeze(p);
      }
  sys.gravity = vec<3>(0.43837115, 0.0, -0.89879405);
  sys.skin = verlet_skin<3>(0.1);
  sys.set_time_step(1e-4, true);
  return sys;
}

template <class System>
void check_same_run(const System& got, const System& want) {
  REQUIRE(got.particles.size() == want.particles.size());
  long long differ = 0;
  for (bpcm::index i = 0; i < got.particles.size(); ++i)
    differ += got.particles.x[i] != want.particles.x[i] ||
              got.particles.v[i] != want.particles.v[i] ||
              got.particles.w[i] != want.particles.w[i];
  CHECK(differ == 0);
  CHECK(got.block_nodes.f == want.block_nodes.f);
  CHECK(got.time == want.time);
  const auto gk = got.history().keys(), wk = want.history().keys();
  CHECK(std::equal(gk.begin(), gk.end(), wk.begin(), wk.end()));
  // The states through the forces they give (a state's padding bytes are not its value).
  REQUIRE(got.contact_forces().size() == want.contact_forces().size());
  long long forces = 0;
  for (std::size_t j = 0; j < got.contact_forces().size(); ++j)
    forces += got.contact_forces()[j].force != want.contact_forces()[j].force ||
              got.contact_forces()[j].torque != want.contact_forces()[j].torque;
  CHECK(forces == 0);
}

std::string error_of(column_system& target, const std::vector<unsigned char>& bytes) {
  try {
    restore_checkpoint(target, bytes, "c.bpcm");
  } catch (const bpcm::error& e) {
    return e.what();
  }
  return "";
}

}  // namespace dem_checkpoint_test

using namespace dem_checkpoint_test;

TEST_CASE("a DEM run written to a checkpoint file and read back continues bit for bit") {
  const long first = 500, then = 500;
  column_system straight = column();
  long long on_block = 0;  // the most particle–block contacts at one step
  for (long s = 0; s < first + then; ++s) {
    straight.step();
    long long n = 0;
    for (const auto& c : straight.contacts()) n += c.key.kind == contact_kind::particle_block;
    on_block = std::max(on_block, n);
  }

  column_system run = column();
  for (long s = 0; s < first; ++s) run.step();
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "bpcm_test_dem_checkpoint.bpcm";
  write_checkpoint(run, file);
  column_system restarted;  // another damping: the file's is read
  read_checkpoint(restarted, file);
  std::filesystem::remove(file);
  CHECK(restarted.damping.alpha == doctest::Approx(0.1));
  CHECK(restarted.time_step() == run.time_step());
  for (long s = 0; s < then; ++s) restarted.step();
  check_same_run(restarted, straight);
  // The scene did what it is for: bonds broke, discs pressed on the floor.
  long long intact = 0;
  straight.visit_pair_history([&](const contact_key&, const auto& st) {
    intact += brittle_mohr_coulomb::intact<2>(st) ? 1 : 0;
  });
  MESSAGE("intact bonds ", intact, ", most block contacts ", on_block);
  CHECK(intact < 12 * 7 + 11 * 8);
  CHECK(on_block > 3);
}

TEST_CASE("a periodic DEM run restarted at a rebuild step continues bit for bit") {
  chute_system straight = chute();
  chute_system run = chute();
  // Step until the next step rebuilds the candidates (and wraps the positions into the cell):
  // a restart rebuilds at its first step, so there the two runs wrap at the same step.
  long s = 0;
  while (s < 300 || !run.skin.needs_rebuild(run.particles.x, run.block_nodes.x)) {
    run.step();
    straight.step();
    ++s;
  }
  REQUIRE(s < 5000);
  chute_system restarted;
  restore_checkpoint(restarted, checkpoint_bytes(run));
  for (long k = 0; k < 400; ++k) restarted.step(), straight.step();
  check_same_run(restarted, straight);
  CHECK(straight.rebuilds() > 3);
}

TEST_CASE("a bad DEM checkpoint is refused with the file and the byte, the system unchanged") {
  column_system run = column();
  for (int s = 0; s < 50; ++s) run.step();
  const std::vector<unsigned char> good = checkpoint_bytes(run);
  column_system target = column();
  const auto before = target.particles.x;

  std::vector<unsigned char> bytes(good.begin(), good.begin() + 100);
  CHECK(error_of(target, bytes).find("bpcm: c.bpcm: byte 100: truncated") == 0);

  bytes = good;
  std::memcpy(bytes.data(), "BPCMCKPT", 8);  // a model's checkpoint
  CHECK(error_of(target, bytes) ==
        "bpcm: c.bpcm: byte 0: not a bpcm DEM system checkpoint (no BPCMDEMC magic)");

  bytes = good;
  bytes[12] = 3;
  CHECK(error_of(target, bytes) ==
        "bpcm: c.bpcm: byte 12: a 3D checkpoint cannot restore a 2D system");

  bytes = good;
  bytes[bytes.size() / 2] ^= 0x40;
  CHECK(error_of(target, bytes).find("checksum mismatch (the file is corrupted)") !=
        std::string::npos);

  chute_system other;
  CHECK_THROWS_WITH_AS(restore_checkpoint(other, good, "c.bpcm"),
                       "bpcm: c.bpcm: byte 12: a 2D checkpoint cannot restore a 3D system",
                       bpcm::error);
  CHECK(target.particles.x == before);
  CHECK(target.time == 0.0);

  column_system part = column();
  part.scene_ids.assign(static_cast<std::size_t>(part.particles.size()), 0);
  CHECK_THROWS_WITH_AS(checkpoint_bytes(part),
                       doctest::Contains("bpcm: checkpoint: the system is one rank's part"),
                       bpcm::error);
}
