// Periodic boundaries (detect/periodic.hpp) and frozen particles in the DEM driver, and the
// thread-count independence of its parallel loops (core/parallel.hpp): a 5,000-sphere run on
// 1 and 2 threads must agree bit for bit.
#include <doctest/doctest.h>

#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <cmath>
#include <random>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "particle/chute_contact.hpp"

using namespace bpcm;

namespace {
using bpcm::test::hooke;

/// Two unit spheres (discs), just touching, approaching along x with a tangential offset, their
/// pair centred at `centre_x` in a cell [0, 10) periodic along every axis but the last.
template <int D>
dem_system<D, linear_spring_dashpot, no_damping, pocm> colliding_pair(double centre_x) {
  dem_system<D, linear_spring_dashpot, no_damping, pocm> sys;
  sys.set_contact(0, 0, hooke);
  for (int k = 0; k < D - 1; ++k) sys.box.set_axis(k, 0.0, 10.0);
  vec<D> xa = vec<D>::Constant(5.0), xb = vec<D>::Constant(5.0);
  xa[0] = centre_x - 0.5;
  xb[0] = centre_x + 0.5;
  xb[1] += 0.1;  // 0.005 apart: contact from step 25 to about 75
  const bpcm::index a = sys.particles.add(xa, 0.5, 1.9099);
  const bpcm::index b = sys.particles.add(xb, 0.5, 1.9099);
  sys.particles.v[a][0] = 1.0;
  sys.particles.v[b][0] = -1.0;
  sys.particles.v[b][D - 1] = 0.2;
  sys.skin = verlet_skin<D>(0.1);
  sys.set_time_step(1e-4, true);
  return sys;
}
}  // namespace

TEST_CASE_TEMPLATE("a collision across a periodic face matches the same collision inside", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  auto inside = colliding_pair<D>(5.0);
  auto across = colliding_pair<D>(0.0);  // particle a starts at x = −0.5, wrapped to 9.5
  for (int s = 0; s < 200; ++s) {
    inside.step();
    across.step();
    if (s == 50) {  // in contact (an impact lasts about π √(m*/kn) = 50 steps)
      REQUIRE(across.contacts().size() == 1);
      REQUIRE(inside.contacts().size() == 1);
      CHECK(across.contacts()[0].shift.norm() == doctest::Approx(10.0));
      CHECK(across.contact_forces()[0].normal ==
            doctest::Approx(inside.contact_forces()[0].normal).epsilon(1e-9));
      CHECK(across.contact_forces()[0].normal > 100.0);
    }
  }
  CHECK(across.contacts().empty());  // they have separated
  // The pair has rebounded (the centres' relative normal velocity changed sign) ...
  CHECK(inside.particles.v[1][0] - inside.particles.v[0][0] > -2.0);
  for (int i = 0; i < 2; ++i) {
    // ... and both runs agree to rounding (their coordinates differ by the period).
    CHECK((across.particles.v[i] - inside.particles.v[i]).norm() < 1e-9);
    if constexpr (D == 2) {
      CHECK(std::abs(across.particles.w[i] - inside.particles.w[i]) < 1e-9);
    } else {
      CHECK((across.particles.w[i] - inside.particles.w[i]).norm() < 1e-9);
    }
    vec<D> d = across.particles.x[i] - inside.particles.x[i];
    d[0] += 5.0;  // the pairs were set up 5 apart
    for (int k = 0; k < D - 1; ++k) d[k] -= 10.0 * std::round(d[k] / 10.0);
    CHECK(d.norm() < 1e-9);
    for (int k = 0; k < D - 1; ++k) {  // wrapped into [0, 10)
      CHECK(across.particles.x[i][k] >= 0.0);
      CHECK(across.particles.x[i][k] < 10.0);
    }
  }
}

TEST_CASE("a frozen particle stays put, keeps its velocity, and that velocity enters the dashpot") {
  dem_system<3, linear_spring_dashpot, no_damping, pocm> sys;
  sys.set_contact(0, 0, hooke);
  const bpcm::index base = sys.particles.add(vec<3>(0.0, 0.0, 0.0), 0.5, 1.9099);
  const bpcm::index top = sys.particles.add(vec<3>(0.0, 0.0, 0.999), 0.5, 1.9099);
  const bpcm::index other = sys.particles.add(vec<3>(1.0005, 0.0, 0.0), 0.5, 1.9099);
  sys.particles.v[base] = vec<3>(0.0, 0.0, 0.3);
  sys.freeze(base);
  sys.freeze(other);
  sys.set_time_step(1e-5, true);
  sys.step();
  // frozen–frozen pairs are not detected (base and other overlap by 5e-4)
  REQUIRE(sys.contacts().size() == 1);
  const double m = sys.particles.m[top];
  // F_n = kn δ − m* γn v_n with m* the free particle's mass and v_n = (v_top − v_base)·n
  CHECK(sys.contact_forces()[0].normal ==
        doctest::Approx(2.0e5 * 1e-3 - m * 50.0 * (0.0 - 0.3)).epsilon(1e-12));
  for (int s = 0; s < 10; ++s) sys.step();
  CHECK(sys.particles.x[base] == vec<3>(0.0, 0.0, 0.0));
  CHECK(sys.particles.v[base] == vec<3>(0.0, 0.0, 0.3));
  CHECK(sys.particles.x[top].z() > 0.999);  // pushed up
}

TEST_CASE("a periodic box shorter than two interaction reaches is rejected") {
  dem_system<2, linear_spring_dashpot, no_damping, pocm> sys;
  sys.set_contact(0, 0, hooke);
  sys.box.set_axis(0, 0.0, 1.5);
  sys.particles.add(vec<2>(0.5, 0.0), 0.5, 1.0);
  sys.particles.add(vec<2>(1.2, 0.0), 0.5, 1.0);
  sys.set_time_step(1e-4, true);
  CHECK_THROWS_WITH_AS(sys.step(), doctest::Contains("periodic_box: axis 0 length 1.5"),
                       bpcm::error);
  CHECK_THROWS_AS(sys.box.set_axis(0, 1.0, 1.0), bpcm::error);
}

TEST_CASE("a 5,000-sphere periodic run with a frozen base is bit-identical on 1 and 2 threads") {
  // Small thread chunks, so that many pairs cross from one chunk to the next.
  auto run = [](int threads, std::size_t particles_per_chunk = 256) {
#if defined(_OPENMP)
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    dem_system<3, linear_spring_dashpot, no_damping, pocm> sys;
    sys.set_contact(0, 0, hooke);
    const int nx = 20, ny = 25, nz = 10;
    const double a = 0.98;  // lattice spacing below the diameter: contacts from the start
    sys.box.set_axis(0, 0.0, nx * a);
    sys.box.set_axis(1, 0.0, ny * a);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const vec<3> x(a * i + 0.01 * u(rng), a * j + 0.01 * u(rng), a * k);
          const bpcm::index p = sys.particles.add(x, 0.5, 1.9099);
          sys.particles.v[p] = vec<3>(u(rng), u(rng), u(rng));
          if (k == 0) sys.freeze(p);
        }
    sys.gravity = vec<3>(0.43837115, 0.0, -0.89879405);
    sys.skin = verlet_skin<3>(0.1);
    sys.particles_per_chunk = particles_per_chunk;
    sys.set_time_step(1e-4, true);
    for (int s = 0; s < 30; ++s) sys.step();
    return sys;
  };
  const auto one = run(1);
  const auto two = run(2);
#if defined(_OPENMP)
  omp_set_num_threads(2);
  CHECK(omp_get_max_threads() == 2);
#endif
  REQUIRE(one.particles.size() == 5000);
  CHECK(one.pair_chunks() > 8);
  CHECK(one.contacts().size() > 5000);  // a dense contact network, across the periodic faces too
  bool across = false;
  for (const auto& c : one.contacts()) across = across || c.shift.norm() > 0.0;
  CHECK(across);
  CHECK(one.particles.x == two.particles.x);
  CHECK(one.particles.v == two.particles.v);
  CHECK(one.particles.w == two.particles.w);
  CHECK(one.particles.f == two.particles.f);
  CHECK(one.particles.torque == two.particles.torque);
  // One chunk (every pair added to both particles at once) against many: the same motion up
  // to the order of some force sums.
  const auto whole = run(1, std::size_t{1} << 30);
  CHECK(whole.pair_chunks() == 1);
  double dx = 0.0, dv = 0.0;
  for (bpcm::index i = 0; i < whole.particles.size(); ++i) {
    dx = std::max(dx, (whole.particles.x[i] - one.particles.x[i]).norm());
    dv = std::max(dv, (whole.particles.v[i] - one.particles.v[i]).norm());
  }
  CHECK(dx < 1e-12);
  CHECK(dv < 1e-9);
}
