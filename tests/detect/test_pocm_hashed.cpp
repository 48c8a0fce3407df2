// Regression: in the hashed grid, a bucket also holds entries of colliding cells; pairs found
// through such entries must not be reported twice (seen as a duplicate contact key in a long
// landslide run, where a few particles had run far off the slope).
#include <doctest/doctest.h>

#include <algorithm>
#include <bpcm/detect.hpp>
#include <bpcm/mesh/structured.hpp>
#include <random>

using namespace bpcm;

TEST_CASE("pocm with far outliers (hashed grid) equals brute force, sorted and unique") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto mesh = structured_rectangle(vec<2>(-5, -2), vec<2>(60, 0), 30, 2);
  const auto facets = free_facets<2>(mesh.nodes, mesh.cells);
  std::vector<aabb<2>> boxes;
  facet_boxes<2>(mesh.nodes, facets, boxes);
  int hashed = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 250 + trial;
    std::vector<vec<2>> x(n);
    std::vector<double> r(n);
    for (int i = 0; i < n; ++i) {
      x[i] = vec<2>(30 * u(rng), 10 * u(rng));
      r[i] = 0.2 + 0.3 * u(rng);
      if (u(rng) < 0.05) x[i] = vec<2>(300 * u(rng), -30 * u(rng));
    }
    candidate_pairs<2> a, b;
    pocm p;
    p.find(span_of<vec<2>>(x), span_of<double>(r), span_of<aabb<2>>(boxes), 0.01, a);
    brute_force{}.find(span_of<vec<2>>(x), span_of<double>(r), span_of<aabb<2>>(boxes), 0.01, b);
    hashed += p.last().hashed;
    CHECK(std::adjacent_find(a.particle_particle.begin(), a.particle_particle.end()) ==
          a.particle_particle.end());
    CHECK(a == b);
  }
  CHECK(hashed > 60);  // the scenes do exercise the hashed grid
}
