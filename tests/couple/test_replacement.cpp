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
