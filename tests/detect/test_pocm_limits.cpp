// POCM's cell indices are int64 conversions of (x - region_lo) / h. Finite but huge coordinates
// (a run that blew up, or a corrupted restart) used to overflow that conversion (undefined
// behaviour, found by the checkpoint fuzzer); they are now rejected with the particles and the
// coordinates named, while far but representable scenes still give the brute-force pairs.
#include <doctest/doctest.h>

#include <bpcm/detect.hpp>
#include <string>
#include <vector>

using namespace bpcm;

namespace {

template <int D>
std::string pocm_error(const std::vector<vec<D>>& x, const std::vector<double>& r,
                       const std::vector<aabb<D>>& boxes = {}) {
  candidate_pairs<D> out;
  pocm p;
  try {
    p.find(span_of<vec<D>>(x), span_of<double>(r), span_of<aabb<D>>(boxes), 0.01, out);
  } catch (const bpcm::error& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("pocm rejects a particle region wider than the grid, naming both end particles") {
  // 1e159 m away with 0.2 m cells: 5e159 cells along x (the fuzzer's case).
  std::vector<vec<2>> x{vec<2>(0, 0), vec<2>(0.15, 0), vec<2>(1e159, 0.5)};
  std::vector<double> r{0.1, 0.1, 0.1};
  const std::string message = pocm_error<2>(x, r);
  INFO(message);
  CHECK(contains(message, "bpcm: pocm: particles 0 (x = 0, radius 0.1) and 2 (x = 1e+159,"));
  CHECK(contains(message, "cells of 0.22 along x, more than the grid's 1e+18"));

  // Coordinates near ±DBL_MAX: the width itself overflows to infinity.
  x = {vec<2>(0.5, -1.7e308), vec<2>(0.5, 1.7e308)};
  r = {1.0, 1.0};
  const std::string overflow = pocm_error<2>(x, r);
  INFO(overflow);
  CHECK(contains(overflow, "particles 0 (y = -1.7e+308, radius 1) and 1 (y = 1.7e+308"));
  CHECK(contains(overflow, "along y"));

  // 3D, the z axis; a negative outlier is the lower end.
  std::vector<vec<3>> x3{vec<3>(0, 0, 0), vec<3>(0, 0, -3e20), vec<3>(0.1, 0, 0)};
  const std::string z = pocm_error<3>(x3, {0.1, 0.1, 0.1});
  INFO(z);
  CHECK(contains(z, "particles 1 (z = -3e+20, radius 0.1) and 0 (z = 0, radius 0.1)"));
}

TEST_CASE("pocm near the limit: far but representable scenes equal brute force") {
  // Two clusters 1e12 m apart (5e12 cells of 0.22 m: hashed), a facet box under each, and one
  // out at 1e300, which lies outside the particle region and is dropped, not rejected.
  std::vector<vec<2>> x;
  std::vector<double> r;
  for (int i = 0; i < 6; ++i) {
    x.emplace_back(0.15 * i, 0.0);
    x.emplace_back(1e12 + 0.15 * i, 0.04 * i);
    r.push_back(0.1);
    r.push_back(0.1);
  }
  std::vector<aabb<2>> boxes(3);
  boxes[0].lo = vec<2>(-50, -0.05), boxes[0].hi = vec<2>(50, -0.01);
  boxes[1].lo = vec<2>(1e12 - 1, -0.05), boxes[1].hi = vec<2>(1e12 + 1, -0.01);
  boxes[2].lo = vec<2>(1e299, 0.0), boxes[2].hi = vec<2>(1e300, 1.0);
  candidate_pairs<2> a, b;
  pocm p;
  p.find(span_of<vec<2>>(x), span_of<double>(r), span_of<aabb<2>>(boxes), 0.01, a);
  brute_force{}.find(span_of<vec<2>>(x), span_of<double>(r), span_of<aabb<2>>(boxes), 0.01, b);
  CHECK(p.last().hashed);
  CHECK(a == b);
  CHECK(a.particle_particle.size() == 10);  // neighbours within each cluster, none across
  CHECK(a.particle_facet.size() == 9);      // all of one cluster, 3 of the other

  // Just inside the limit along one axis: accepted.
  std::vector<vec<2>> edge{vec<2>(0, 0), vec<2>(0.9e18 * 0.22, 0)};
  CHECK(pocm_error<2>(edge, {0.1, 0.1}).empty());
}
