#include <doctest/doctest.h>

#include "approx.hpp"
#include "support.hpp"

#include <array>
#include <bpcm/couple/replacement.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <string>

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
vec<D> nodal_momentum(const element_snapshot<D>& e) {
  vec<D> p = vec<D>::Zero();
  for (int j = 0; j <= D; ++j) p += e.mass / (D + 1) * e.v[j];
  return p;
}
}  // namespace

TEST_CASE_TEMPLATE("single particle: inscribed, whole mass, momentum kept, no energy made", T,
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
    // No kinetic energy is made: not above the element's true (consistent-mass) kinetic energy,
    // itself not above the lumped nodes' energy.
    CHECK(detail::kinetic_energy<D>(out) <= e.consistent_kinetic_energy() * (1 + 1e-14));
    CHECK(e.consistent_kinetic_energy() <= e.lumped_kinetic_energy() * (1 + 1e-14));
    CHECK(p.element == 3);
  }
}

namespace {
/// ∫ (x − c)(x − c)ᵀ dm of a uniform simplex from its own formulas: a triangle's polar moment
/// m (a² + b² + c²)/36 (the side lengths), and a tetrahedron's ∫ x xᵀ dV = V/20 (Σ x_j x_jᵀ +
/// (Σ x_j)(Σ x_j)ᵀ) taken about the centroid.
double polar_moment(const element_snapshot<2>& e) {
  double sides = 0.0;
  for (int i = 0; i < 3; ++i) sides += (e.x[(i + 1) % 3] - e.x[i]).squaredNorm();
  return e.mass * sides / 36.0;
}
mat<3> second_moment(const element_snapshot<3>& e) {
  mat<3> s = mat<3>::Zero();
  vec<3> sum = vec<3>::Zero();
  for (const auto& x : e.x) s += x * x.transpose(), sum += x;
  const vec<3> c = sum / 4.0;
  return e.mass / 20.0 * (s + sum * sum.transpose()) - e.mass * c * c.transpose();
}

/// Sets the element's nodes on the rigid motion v + ω × (x − c).
template <int D>
void move_rigidly(element_snapshot<D>& e, const vec<D>& v, const angular<D>& w) {
  const vec<D> c = e.centroid();
  for (int j = 0; j <= D; ++j) e.v[j] = v + dimension<D>::spin_velocity(w, e.x[j] - c);
}
}  // namespace

TEST_CASE_TEMPLATE("replacement of a translating, spinning element makes no kinetic energy", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // An element translating at 1 m/s and spinning at 10 rad/s: its true kinetic energy is
  // ½ m v² + ½ ω·J ω with J its inertia about the centroid, (D + 2) times less spin energy than
  // its lumped nodes carry. Keeping the nodes' angular momentum in the inscribed ball multiplied
  // the element's kinetic energy 11× (tri3) and 22× (tet4); the particles now take Eq. 29's
  // velocities and the element's spin, within the true kinetic energy.
  constexpr int D = T::value;
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    auto e = random_element<D>(rng);
    for (auto& x : e.x) x *= 0.5;  // a 0.5 m element
    vec<D> v = vec<D>::Zero();
    v[0] = 1.0;
    angular<D> w;
    double rotational = 0.0;
    if constexpr (D == 2) {
      w = 10.0;
      rotational = 0.5 * w * w * polar_moment(e);
    } else {
      w = vec<3>(3.0, -4.0, 12.0).normalized() * 10.0;
      const mat<3> s = second_moment(e);
      rotational = 0.5 * w.dot((s.trace() * mat<3>::Identity() - s) * w);
    }
    move_rigidly<D>(e, v, w);
    const double translation = 0.5 * e.mass * v.squaredNorm();
    CHECK(e.consistent_kinetic_energy() == bpcm::test::rel(translation + rotational));
    // The lumped nodes carry D + 2 times the true spin energy.
    CHECK(e.lumped_kinetic_energy() - translation == bpcm::test::rel((D + 2) * rotational));
    CHECK(std::sqrt(dimension<D>::squared_norm(e.spin() - w)) < 1e-12 * 10.0);
    for (int policy = 0; policy < 2; ++policy) {
      std::vector<spawned_particle<D>> out;
      if (policy == 0) {
        single_particle::generate(single_particle::params{}, e, rng, out);
      } else {
        random_cluster::params p;
        p.count = 40;
        random_cluster::generate(p, e, rng, out);
      }
      const double k = detail::kinetic_energy<D>(out);
      INFO("policy ", policy, ": particles ", k, " J, element true ", translation + rotational,
           " J, lumped ", e.lumped_kinetic_energy(), " J");
      CHECK(k <= (translation + rotational) * (1 + 1e-13));
      vec<D> momentum = vec<D>::Zero();
      for (const auto& q : out) momentum += q.mass * q.v;
      CHECK((momentum - e.mass * v).norm() < 1e-12 * e.mass);
      if (policy == 0) {
        // The ball's inertia is below the element's about every axis here: it spins with the
        // element, and keeps that share of the spin angular momentum.
        CHECK(std::sqrt(dimension<D>::squared_norm(out[0].omega - w)) < 1e-12 * 10.0);
        CHECK(k == bpcm::test::rel(translation + 0.5 * dimension<D>::inertia_factor * e.mass *
                                                     out[0].radius * out[0].radius *
                                                     dimension<D>::squared_norm(w)));
      } else {
        // A cluster samples the rotation with its centres and spins: most of the true energy.
        CHECK(k > translation + 0.5 * rotational);
      }
    }
  }
}

TEST_CASE("a deforming element's energy cap: the spin is scaled to the true kinetic energy") {
  // A pure shear rate (no rotation) has a kinetic energy of deformation that a single particle
  // cannot carry (it only translates and spins), and a stretching that is mostly spin is capped.
  element_snapshot<2> e;
  e.element = 0;
  e.x = {vec<2>(0, 0), vec<2>(1, 0), vec<2>(0, 1)};
  e.mass = 2.0;
  mat<2> grad;
  grad << 0.0, 50.0, 0.0, 0.0;  // simple shear: spin −25 rad/s, strain rate 25/s
  for (int j = 0; j < 3; ++j) e.v[j] = grad * (e.x[j] - e.centroid());
  std::vector<spawned_particle<2>> out;
  std::mt19937_64 rng(1);
  single_particle::generate(single_particle::params{}, e, rng, out);
  const double k = detail::kinetic_energy<2>(out);
  CHECK(k <= e.consistent_kinetic_energy() * (1 + 1e-14));
  CHECK(out[0].v.norm() < 1e-12);
  CHECK(out[0].omega < 0.0);  // the sense of the element's rotation
  CHECK(std::abs(out[0].omega) <= 25.0 * (1 + 1e-14));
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

namespace {
/// Eq. 22's mean radius for n particles in e, written out here.
template <int D>
double eq22(const element_snapshot<D>& e, int n) {
  return D == 2 ? std::sqrt(e.measure() / (std::numbers::pi * n))
                : std::cbrt(3 * e.measure() / (4 * std::numbers::pi * n));
}

/// The largest count n ≤ p.count whose Eq. 22 range, mean(n)·(1 ± √3 cov), starts at or above
/// min_radius_ratio × the inscribed radius; at least 1.
template <int D>
int bounded_count(const random_cluster::params& p, const element_snapshot<D>& e) {
  const double r_min = p.min_radius_ratio * e.inner_distance(e.centroid());
  int n = p.count;
  while (n > 1 && eq22(e, n) * (1 - std::sqrt(3.0) * p.radius_cov) < r_min) --n;
  return n;
}

/// What every cluster keeps: Eq. 23 masses summing to the element's, the momentum m v_c, no
/// kinetic energy beyond the element's true one, the mass centre on the centroid, the centres
/// inside, the element's stress (for Eq. 30) and its id. The centring shifts the whole cluster
/// and then pushes the centres back inside, for 100 rounds at most: a cluster of a few large
/// particles that press on the sides settles slowly, to some 1e-6 (2D) and 1e-5 (3D) of the
/// element's size, bounded or not (the worst of 200 13-particle tet4 clusters without a bound:
/// 1.1e-5). The tolerance below is 1e-4 of the size, against 1e-12 for the 100-particle cluster
/// above.
template <int D>
void check_cluster(const element_snapshot<D>& e, const std::vector<spawned_particle<D>>& out) {
  double mass = 0.0;
  vec<D> momentum = vec<D>::Zero(), first_moment = vec<D>::Zero();
  for (const auto& q : out) {
    mass += q.mass;
    momentum += q.mass * q.v;
    first_moment += q.mass * q.x;
    // Eq. 23: the mass in proportion to the ball's measure.
    CHECK(q.mass / dimension<D>::ball_volume(q.radius) ==
          bpcm::test::rel(out[0].mass / dimension<D>::ball_volume(out[0].radius)).epsilon(1e-13));
    CHECK(e.inner_distance(q.x) > 0.0);
    CHECK(q.stress == e.stress);
    CHECK(q.element == e.element);
  }
  CHECK(mass == bpcm::test::rel(e.mass).epsilon(1e-14));
  CHECK((momentum - nodal_momentum(e)).norm() < 1e-12 * e.mass);
  CHECK((momentum - e.mass * e.velocity_at(e.centroid())).norm() < 1e-12 * e.mass);
  CHECK(detail::kinetic_energy<D>(out) <= e.consistent_kinetic_energy() * (1 + 1e-13));
  CHECK((first_moment / mass - e.centroid()).norm() < 1e-4 * std::pow(e.measure(), 1.0 / D));
}
}  // namespace

TEST_CASE_TEMPLATE("random cluster with a radius bound: fewer, larger particles, Eq. 22 for them",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // The smallest radius sets a particle's stable step on rock contacts. With the bound every
  // radius is at least min_radius_ratio × the inscribed radius, the count is the largest whose
  // Eq. 22 range stays above it, and mass, momentum, energy and mass centre are kept as for any
  // cluster. The unit simplex's 100-particle range starts at 0.08 (tri3) and 0.25 (tet4) of its
  // inscribed radius; the largest bound leaves one particle.
  constexpr int D = T::value;
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 6; ++trial) {
    auto e = random_element<D>(rng);
    if (trial % 2 == 1) {
      vec<D> v = vec<D>::Zero();
      v[D - 1] = -2.0;
      angular<D> w;
      if constexpr (D == 2)
        w = 10.0;
      else
        w = vec<3>(3.0, -4.0, 12.0).normalized() * 10.0;
      move_rigidly<D>(e, v, w);
    }
    for (const double ratio : D == 2 ? std::array{0.12, 0.3, 0.8} : std::array{0.3, 0.5, 0.8}) {
      random_cluster::params p;
      p.count = 100;
      p.min_radius_ratio = ratio;
      const double inradius = e.inner_distance(e.centroid());
      const double r_min = ratio * inradius;
      const int n = bounded_count(p, e);
      CAPTURE(trial);
      CAPTURE(ratio);
      CAPTURE(n);
      REQUIRE(n < 100);  // the bound is reached at every ratio here
      CHECK(random_cluster::particle_count<D>(p, e.measure(), inradius) == n);
      std::vector<spawned_particle<D>> out;
      random_cluster::generate(p, e, rng, out);
      REQUIRE(static_cast<int>(out.size()) == n);
      // Eq. 22 for the count used: every radius in mean(n)·(1 ± √3 cov), none below r_min.
      // One particle does not fit even its own range above r_min, and takes the mean itself.
      const double mean = eq22(e, n), half = std::sqrt(3.0) * p.radius_cov * mean;
      const bool one_at_mean = n == 1 && mean - half < r_min;
      double smallest = out[0].radius;
      for (const auto& q : out) {
        smallest = std::min(smallest, q.radius);
        CHECK(q.radius >= r_min);
        CHECK(q.radius >= (mean - half) * (1 - 1e-14));
        CHECK(q.radius <= (mean + half) * (1 + 1e-14));
      }
      if (one_at_mean) CHECK(out[0].radius == bpcm::test::rel(mean).epsilon(1e-15));
      // One particle more would reach below the bound.
      CHECK(eq22(e, n + 1) * (1 - std::sqrt(3.0) * p.radius_cov) < r_min);
      if (trial == 0)
        MESSAGE(D, "D, ratio ", ratio, ": particles ", n, ", the smallest ", smallest / inradius,
                " of the inscribed radius");
      check_cluster<D>(e, out);
    }
  }
}

TEST_CASE("random cluster bound on a paper-size bedding element: 15 particles instead of 100") {
  // Half of an 8.33 m × 3.33 m quad, 100 particles with cov 0.3: Eq. 22's mean is 0.210 m, its
  // range starts at 0.101 m, a tenth of the inscribed radius (1.031 m, the centroid's distance
  // to the hypotenuse). A bound of a quarter of it (0.258 m) leaves 15 particles of mean
  // 0.542 m, the smallest at least 2.5 times the unbounded smallest: a particle's stable step
  // on rock contacts grows with its radius.
  element_snapshot<2> e;
  e.element = 7;
  e.x = {vec<2>(0, 0), vec<2>(8.33, 0), vec<2>(8.33, 3.33)};
  e.mass = 2600.0 * e.measure();
  move_rigidly<2>(e, vec<2>(1.5, -0.8), 0.4);
  e.stress << -2e6, -1e6, 3e5;
  const double inradius = e.inner_distance(e.centroid());
  CHECK(inradius == bpcm::test::rel(2 * e.measure() / (3 * (e.x[2] - e.x[0]).norm())));
  CHECK(inradius == doctest::Approx(1.0307).epsilon(1e-4));
  random_cluster::params p;  // 100 particles, cov 0.3
  std::mt19937_64 a(3), b(3);
  std::vector<spawned_particle<2>> free, bounded;
  random_cluster::generate(p, e, a, free);
  p.min_radius_ratio = 0.25;
  random_cluster::generate(p, e, b, bounded);
  REQUIRE(free.size() == 100);
  REQUIRE(bounded.size() == 15);
  CHECK(bounded_count(p, e) == 15);
  auto smallest = [](const auto& ps) {
    double r = ps[0].radius;
    for (const auto& q : ps) r = std::min(r, q.radius);
    return r;
  };
  const double lower_100 = eq22(e, 100) * (1 - std::sqrt(3.0) * 0.3);
  CHECK(lower_100 == doctest::Approx(0.1009).epsilon(1e-3));
  CHECK(smallest(free) >= lower_100);
  CHECK(smallest(free) < 0.25 * inradius);
  CHECK(smallest(bounded) >= 0.25 * inradius);
  CHECK(smallest(bounded) >= 2.5 * smallest(free));
  CHECK(eq22(e, 15) == doctest::Approx(0.5425).epsilon(1e-3));
  MESSAGE("bedding element: inscribed radius ", inradius, " m, Eq. 22 mean ", eq22(e, 100),
          " m; smallest radius ", smallest(free), " m of 100, ", smallest(bounded), " m of ",
          bounded.size(), " with the bound 0.25");
  check_cluster<2>(e, free);
  check_cluster<2>(e, bounded);
}

TEST_CASE_TEMPLATE("random cluster: a ratio of 0, or a bound not reached, changes nothing", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // The same particles, bit for bit, from the same seed: the default ratio is 0, and a bound
  // below the lower end of Eq. 22's range for `count` leaves the count and the draws alone.
  constexpr int D = T::value;
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 4; ++trial) {
    const auto e = random_element<D>(rng);
    for (const int count : {1, 5, 40}) {
      random_cluster::params plain;
      plain.count = count;
      const double lower = eq22(e, count) * (1 - std::sqrt(3.0) * plain.radius_cov);
      const double inradius = e.inner_distance(e.centroid());
      for (const double ratio : {0.0, std::min(0.9 * lower / inradius, 0.99)}) {
        random_cluster::params p = plain;
        p.min_radius_ratio = ratio;
        CHECK(random_cluster::particle_count<D>(p, e.measure(), inradius) == count);
        std::mt19937_64 a(99 + trial), b(99 + trial);
        std::vector<spawned_particle<D>> before, after;
        random_cluster::generate(plain, e, a, before);
        random_cluster::generate(p, e, b, after);
        REQUIRE(after.size() == before.size());
        for (std::size_t i = 0; i < before.size(); ++i) {
          CHECK(after[i].x == before[i].x);
          CHECK(after[i].v == before[i].v);
          CHECK(after[i].radius == before[i].radius);
          CHECK(after[i].mass == before[i].mass);
          CHECK(dimension<D>::squared_norm(after[i].omega - before[i].omega) == 0.0);
        }
        CHECK(a() == b());  // the same number of draws
      }
    }
  }
}

TEST_CASE_TEMPLATE("random cluster: one particle of Eq. 22's radius where even one would be small",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // In a regular simplex Eq. 22's radius for one particle is 1.29 (triangle) and 1.49
  // (tetrahedron) times the inscribed radius; with cov 0.3 its range starts at 0.62 and 0.72
  // of it, so a bound of 0.9 leaves one particle with the mean radius itself, the whole mass,
  // at the centroid.
  constexpr int D = T::value;
  element_snapshot<D> e;
  e.element = 4;
  if constexpr (D == 2)
    e.x = {vec<2>(0, 0), vec<2>(1, 0), vec<2>(0.5, std::sqrt(3.0) / 2)};
  else
    e.x = {vec<3>(1, 1, 1), vec<3>(-1, 1, -1), vec<3>(1, -1, -1), vec<3>(-1, -1, 1)};
  e.mass = 5.0;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : e.v)
    for (int k = 0; k < D; ++k) v[k] = u(rng);
  const double inradius = e.inner_distance(e.centroid());
  CHECK(eq22(e, 1) / inradius == doctest::Approx(D == 2 ? 1.2861 : 1.4900).epsilon(1e-4));
  random_cluster::params p;
  p.min_radius_ratio = 0.9;
  std::vector<spawned_particle<D>> out;
  random_cluster::generate(p, e, rng, out);
  REQUIRE(out.size() == 1);
  CHECK(out[0].radius == bpcm::test::rel(eq22(e, 1)).epsilon(1e-15));
  CHECK(out[0].radius > inradius);
  CHECK(out[0].mass == e.mass);
  CHECK((out[0].x - e.centroid()).norm() < 1e-12);
  check_cluster<D>(e, out);
  // Just below the lower end of one particle's range the spread is kept.
  p.min_radius_ratio = 0.99 * eq22(e, 1) * (1 - std::sqrt(3.0) * p.radius_cov) / inradius;
  out.clear();
  random_cluster::generate(p, e, rng, out);
  REQUIRE(out.size() == 1);
  CHECK(out[0].radius != eq22(e, 1));
}

TEST_CASE("random cluster rejects a radius bound outside [0, 1) by name") {
  element_snapshot<2> e;
  e.element = 2;
  e.x = {vec<2>(0, 0), vec<2>(1, 0), vec<2>(0, 1)};
  e.v = {vec<2>::Zero(), vec<2>::Zero(), vec<2>::Zero()};
  e.mass = 1.0;
  std::mt19937_64 rng(1);
  for (const double bad : {-0.1, 1.0, 2.5, std::numeric_limits<double>::quiet_NaN()}) {
    random_cluster::params p;
    p.min_radius_ratio = bad;
    std::vector<spawned_particle<2>> out;
    CAPTURE(bad);
    const std::string what =
        bpcm::test::message_of([&] { random_cluster::generate(p, e, rng, out); });
    CHECK(what.find("bpcm: random_cluster") == 0);
    CHECK(what.find("min_radius_ratio") != std::string::npos);
    CHECK(what.find("[0, 1)") != std::string::npos);
    if (!std::isnan(bad)) CHECK(what.find("got " + bpcm::detail::concat(bad)) != std::string::npos);
    CHECK(out.empty());
    CHECK_THROWS_WITH(random_cluster::particle_count<2>(p, e.measure(), 0.2),
                      doctest::Contains("random_cluster"));
  }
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
