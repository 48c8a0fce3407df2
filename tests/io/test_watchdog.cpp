#include <doctest/doctest.h>

#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/watchdog.hpp>
#include <bpcm/solve/model.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

using namespace bpcm;

namespace {
struct particles_2d {
  static constexpr int dim = 2;
  using element = tri3;
  using block_law = linear_elastic;
  using contact_law = brittle_mohr_coulomb;
  using generation = single_particle;
};

model<particles_2d> pair_in_contact() {
  model<particles_2d> m;
  contact_material c;
  c.young = 1e8;
  c.poisson = 0.25;
  c.friction_deg = 30;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  m.add_particle(vec<2>(0, 0), 0.1, 2500.0, 0);
  m.add_particle(vec<2>(0.19, 0.0), 0.1, 2500.0, 0);  // 1 cm overlap
  return m;
}
}  // namespace

TEST_CASE("watchdog: a NaN velocity stops the run with the particle, step and time") {
  model<particles_2d> m = pair_in_contact();
  m.use_stable_time_step();
  watchdog dog;
  m.run_until(5 * m.time_step(), dog);
  m.particles.v[1][1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(dog(m), doctest::Contains("bpcm: watchdog: particle 1 has a non-finite "
                                              "velocity"));
  CHECK_THROWS_WITH(dog(m), doctest::Contains("at step 5, t = "));
  m.particles.v[1][1] = 0.0;
  m.particles.w[0] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(dog(m), doctest::Contains("particle 0 has a non-finite angular velocity inf"));
  CHECK_THROWS_WITH(watchdog(-1.0), "bpcm: watchdog: the speed limit must be > 0 m/s, got -1");
}

TEST_CASE("watchdog: a forced unstable step runs away; the last good state is written") {
  model<particles_2d> m;
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 4, 4),
              {2000.0, linear_elastic::params{elastic_moduli::from_young_poisson(1e7, 0.3)}}, 0);
  m.blocks.nodes.v[7] = vec<2>(0.01, -0.02);  // a small disturbance that an unstable step grows
  const double courant = m.blocks.critical_time_step();
  m.set_time_step(3.0 * courant, true);  // forced above the stable limit
  const auto dump = std::filesystem::path(BPCM_TEST_BINARY_DIR) / "watchdog_last_good.bpcm";
  std::filesystem::remove(dump);
  watchdog dog(50.0, 1, dump);
  std::string message;
  try {
    m.run_until(1.0, dog);
  } catch (const bpcm::error& e) {
    message = e.what();
  }
  INFO(message);
  CHECK(message.find("bpcm: watchdog: block node ") == 0);
  CHECK(message.find("runs away: speed ") != std::string::npos);
  CHECK(message.find("exceeds the watchdog limit 50 m/s at step " + std::to_string(m.step_count)) !=
        std::string::npos);
  CHECK(message.find("written to " + dump.string()) != std::string::npos);
  CHECK(m.time < 1.0);
  model<particles_2d> last;
  read_checkpoint(last, dump);
  CHECK(last.step_count == m.step_count - 1);
  for (bpcm::index i = 0; i < last.blocks.nodes.size(); ++i)
    CHECK(last.blocks.nodes.v[i].norm() <= 50.0);
}
