// The uniaxial compression test on model<Config> with replacement of failed elements
// (examples/scenes/uniaxial_model.hpp), on a reduced mesh: replacement acts only
// past the peak, so the UCS is that of the block-only run; a run repeats bit for bit.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "scenes/uniaxial_model.hpp"

namespace {

uniaxial::options small_sample(int elements) {
  uniaxial::options o;  // E = 30 GPa, ν = 0.25, c = 3 MPa, σt = 1 MPa, φ = 45°, ψ = 10°
  o.elements = elements;
  return o;
}

struct outcome {
  uniaxial::result r;
  std::vector<bpcm::vec<2>> particles;
  std::size_t replaced = 0;
  bpcm::index live = 0;
};

template <class Generation>
outcome ucs(uniaxial::replacement_mode mode, std::uint64_t seed, int elements) {
  uniaxial::model_options mo;
  mo.replace = mode;
  mo.seed = seed;
  mo.cluster_count = 8;
  const uniaxial::options o = small_sample(elements);
  uniaxial::model_for<2, Generation> m(seed, bpcm::local_damping(o.damping));
  outcome out;
  out.r = uniaxial::run_model<2, Generation>(
      o, mo, [](const auto&, double, double, bool) {}, &m);
  out.particles = m.particles.x;
  out.replaced = m.replacements.size();
  out.live = m.live_elements();
  return out;
}

}  // namespace

TEST_CASE("uniaxial compression with single-particle replacement keeps the UCS peak") {
  const outcome none = ucs<bpcm::single_particle>(uniaxial::replacement_mode::none, 1, 400);
  const outcome single = ucs<bpcm::single_particle>(uniaxial::replacement_mode::single, 1, 400);
  MESSAGE("peak without replacement ", none.r.peak_stress, " Pa, with ", single.r.peak_stress,
          " Pa; ", single.replaced, " elements replaced; analytical ", none.r.analytical_peak);
  CHECK(none.replaced == 0);
  CHECK(none.particles.empty());
  // Replacement did happen, one particle per element, and the elements left the mesh.
  CHECK(single.replaced > 0);
  CHECK(single.particles.size() == single.replaced);
  CHECK(single.live + static_cast<bpcm::index>(single.replaced) == none.live);
  CHECK(std::abs(single.r.peak_stress / none.r.peak_stress - 1.0) <= 0.02);
  CHECK(std::abs(none.r.peak_stress / none.r.analytical_peak - 1.0) <= 0.02);
  // Both runs soften past the peak.
  CHECK(single.r.stress.back() < 0.5 * single.r.peak_stress);
}

TEST_CASE("a uniaxial run with replacement is bit-identical when repeated with the same seed" *
          doctest::test_suite("release_only")) {
  // Random clusters on 200 elements: the few elements that fail late in the run are replaced by
  // 8 particles each, whose contacts need a much smaller step (kept short for the test's time).
  const outcome a = ucs<bpcm::random_cluster>(uniaxial::replacement_mode::cluster, 7, 200);
  const outcome b = ucs<bpcm::random_cluster>(uniaxial::replacement_mode::cluster, 7, 200);
  REQUIRE(a.replaced > 0);
  CHECK(a.particles.size() == 8 * a.replaced);
  CHECK(a.r.steps == b.r.steps);
  CHECK(a.r.stress == b.r.stress);  // exact equality of every sample
  REQUIRE(a.particles.size() == b.particles.size());
  bool same = true;
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    same = same && a.particles[i] == b.particles[i];
  CHECK(same);
  // The clusters take over their elements' stress without a kick (Eq. 30 side by side): the
  // peak is that of the block-only run and the sample softens after it, with no second peak.
  const outcome none = ucs<bpcm::single_particle>(uniaxial::replacement_mode::none, 7, 200);
  CHECK(std::abs(a.r.peak_stress / none.r.peak_stress - 1.0) <= 0.02);
  CHECK(a.r.stress.back() < 0.5 * a.r.peak_stress);
  // Another seed places the cluster particles elsewhere (the seed is what makes it repeat).
  const outcome c = ucs<bpcm::random_cluster>(uniaxial::replacement_mode::cluster, 8, 200);
  REQUIRE(c.replaced > 0);
  CHECK(c.particles[0] != a.particles[0]);
}
