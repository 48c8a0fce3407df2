#include <doctest/doctest.h>

#include "approx.hpp"

#include <bpcm/couple/replacement.hpp>
#include <random>

using namespace bpcm;

namespace {
template <int D>
element_snapshot<D> random_element(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  element_snapshot<D> e;
  e.element = 3;
  for (int j = 0; j <= D; ++j) {
    for (int k = 0; k < D; ++k) e.v[j][k] = u(rng);
    e.x[j] = vec<D>::Zero();
    if (j > 0) e.x[j][j - 1] = 1.0;  // the unit simplex ...
  }
  for (auto& p : e.x) p += 0.2 * vec<D>::NullaryExpr([&] { return u(rng); }) + vec<D>::Constant(2);
  e.mass = 7.5;
  e.stress.setConstant(-1e5);
  return e;
}

template <int D>
angular<D> nodal_angular_momentum(const element_snapshot<D>& e) {
  angular<D> l = dimension<D>::zero_angular();
  for (int j = 0; j <= D; ++j) l += e.mass / (D + 1) * dimension<D>::torque(e.x[j], e.v[j]);
  return l;
}
template <int D>
vec<D> nodal_momentum(const element_snapshot<D>& e) {
  vec<D> p = vec<D>::Zero();
  for (int j = 0; j <= D; ++j) p += e.mass / (D + 1) * e.v[j];
  return p;
}
}  // namespace

TEST_CASE_TEMPLATE("single particle: inscribed, whole mass, momentum and spin conserved", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const auto e = random_element<D>(rng);
    std::vector<spawned_particle<D>> out;
    single_particle::generate(single_particle::params{}, e, rng, out);
    REQUIRE(out.size() == 1);
    const auto& p = out[0];
    CHECK(p.mass == e.mass);
    CHECK((p.x - e.centroid()).norm() < 1e-14);
    CHECK(p.radius == bpcm::test::rel(e.inner_distance(e.centroid())));
    CHECK(p.radius > 0.0);
    CHECK(((p.mass * p.v) - nodal_momentum(e)).norm() < 1e-12);
    const angular<D> l = p.mass * dimension<D>::torque(p.x, p.v) +
                         dimension<D>::inertia_factor * p.mass * p.radius * p.radius * p.omega;
    const angular<D> diff = l - nodal_angular_momentum(e);
    if constexpr (D == 2) {
      CHECK(std::abs(diff) < 1e-12);
    } else {
      CHECK(diff.norm() < 1e-12);
    }
    CHECK(p.element == 3);
  }
}

TEST_CASE("single particle in an equilateral triangle has the inradius") {
  element_snapshot<2> e;
  e.x = {vec<2>(0, 0), vec<2>(1, 0), vec<2>(0.5, std::sqrt(3.0) / 2)};
  e.v = {vec<2>::Zero(), vec<2>::Zero(), vec<2>::Zero()};
  e.mass = 1.0;
  std::vector<spawned_particle<2>> out;
  std::mt19937_64 rng(1);
  single_particle::generate(single_particle::params{}, e, rng, out);
  CHECK(out[0].radius == bpcm::test::rel(std::sqrt(3.0) / 6.0));
  // A rigid rotation of the element: the particle spins the same way.
  const double w = 2.0;
  for (int j = 0; j < 3; ++j) e.v[j] = dimension<2>::spin_velocity(w, e.x[j] - e.centroid());
  out.clear();
  single_particle::generate(single_particle::params{}, e, rng, out);
  CHECK(out[0].omega > 0.0);
  CHECK(e.spin() == bpcm::test::rel(w));
}

TEST_CASE_TEMPLATE("random cluster: count, exact mass and momentum, inside, reproducible", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  std::mt19937_64 rng(5);
  const auto e = random_element<D>(rng);
  random_cluster::params p;
  p.count = 100;
  std::mt19937_64 a(42), b(42);
  std::vector<spawned_particle<D>> out, again;
  random_cluster::generate(p, e, a, out);
  random_cluster::generate(p, e, b, again);
  REQUIRE(out.size() == 100);
  double mass = 0.0, sum_r = 0.0, overlap = 0.0;
  vec<D> momentum = vec<D>::Zero(), first_moment = vec<D>::Zero();
  for (std::size_t i = 0; i < out.size(); ++i) {
    mass += out[i].mass;
    momentum += out[i].mass * out[i].v;
    first_moment += out[i].mass * out[i].x;
    sum_r += out[i].radius;
    CHECK(e.inner_distance(out[i].x) > 0.0);
    CHECK(out[i].x == again[i].x);
    for (std::size_t j = i + 1; j < out.size(); ++j)
      overlap += std::max(0.0, out[i].radius + out[j].radius - (out[j].x - out[i].x).norm());
  }
  CHECK(mass == bpcm::test::rel(e.mass).epsilon(1e-14));
  CHECK((momentum - nodal_momentum(e)).norm() < 1e-12);
  // The mass centre is the element's centroid: no potential energy is made by the replacement.
  CHECK((first_moment / mass - e.centroid()).norm() < 1e-12 * std::cbrt(e.measure()));
  // Eq. 22 mean radius.
  const double expected = D == 2 ? std::sqrt(e.measure() / (std::numbers::pi * 100))
                                 : std::cbrt(3 * e.measure() / (4 * std::numbers::pi * 100));
  CHECK(sum_r / 100 == bpcm::test::rel(expected).epsilon(0.06));
  // Eq. 22 packs a solid measure of (1 + cov²) times the element's into it, so overlaps cannot
  // vanish; the sweeps keep them to about a tenth of a radius per touching pair.
  CHECK(overlap / 100 / expected < (D == 2 ? 0.5 : 1.0));
}

TEST_CASE("replacement rejects a degenerate element by name") {
  element_snapshot<2> e;
  e.element = 12;
  e.x = {vec<2>(0, 0), vec<2>(1, 0), vec<2>(2, 0)};
  e.v = {vec<2>::Zero(), vec<2>::Zero(), vec<2>::Zero()};
  e.mass = 1.0;
  std::vector<spawned_particle<2>> out;
  std::mt19937_64 rng(1);
  CHECK_THROWS_WITH(single_particle::generate(single_particle::params{}, e, rng, out),
                    doctest::Contains("element 12 is degenerate or inverted"));
}
