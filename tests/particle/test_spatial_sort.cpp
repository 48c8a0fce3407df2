// Spatial sorting of the particle store (solve/spatial_sort.hpp, dem_system::sort_every): a
// sorted run is the same physics as an unsorted one (same contacts, same kinetic energy and
// positions up to round-off), particles are tracked through particle_ids(), and the Morton
// order does bring neighbours together in memory.
#include <doctest/doctest.h>

#include <algorithm>
#include <bpcm/detect/pocm.hpp>
#include <bpcm/law/brittle_mohr_coulomb.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <cmath>
#include <numeric>
#include <random>

#include "particle/chute_contact.hpp"

using namespace bpcm;

namespace {
using bpcm::test::hooke;

/// A dense, shuffled periodic layer on a frozen base (the chute set-up, small), stepped `steps`
/// times with a small skin so that the candidates are rebuilt (and sorted) several times.
template <int D>
dem_system<D, linear_spring_dashpot, no_damping, pocm> shuffled_layer(long sort_every, int steps) {
  dem_system<D, linear_spring_dashpot, no_damping, pocm> sys;
  sys.set_contact(0, 0, hooke);
  const int side = D == 2 ? 60 : 10, nz = 8;
  const double a = 0.98;
  for (int k = 0; k < D - 1; ++k) sys.box.set_axis(k, 0.0, side * a);
  std::vector<vec<D>> x;
  for (int z = 0; z < nz; ++z)
    for (int j = 0; j < (D == 3 ? side : 1); ++j)
      for (int i = 0; i < side; ++i) {
        vec<D> p;
        p[0] = a * i;
        if constexpr (D == 3) p[1] = a * j;
        p[D - 1] = a * z;
        x.push_back(p);
      }
  std::mt19937 rng(11);
  std::shuffle(x.begin(), x.end(), rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const vec<D>& p : x) {
    vec<D> q = p;
    for (int k = 0; k < D - 1; ++k) q[k] += 0.01 * u(rng);
    const bpcm::index i = sys.particles.add(q, 0.5, 1.9099);
    for (int k = 0; k < D; ++k) sys.particles.v[i][k] = u(rng);
    if (p[D - 1] == 0.0) sys.freeze(i);
  }
  sys.gravity = vec<D>::Zero();
  sys.gravity[0] = 0.43837115;
  sys.gravity[D - 1] = -0.89879405;
  sys.skin = verlet_skin<D>(0.01);
  sys.sort_every = sort_every;
  sys.set_time_step(1e-4, true);
  for (int s = 0; s < steps; ++s) sys.step();
  return sys;
}

template <int D>
void check_sorted_run() {
  const int steps = 120;
  const auto plain = shuffled_layer<D>(0, steps);
  const auto sorted = shuffled_layer<D>(1, steps);
  CHECK(plain.sorts() == 0);
  CHECK(sorted.sorts() == sorted.rebuilds());
  CHECK(sorted.rebuilds() >= 3);  // sorted several times during the run
  const std::vector<bpcm::index> ids = sorted.particle_ids();
  const auto n = static_cast<std::size_t>(plain.particles.size());
  REQUIRE(ids.size() == n);
  std::vector<bpcm::index> seen = ids;
  std::sort(seen.begin(), seen.end());
  std::vector<bpcm::index> all(n);
  std::iota(all.begin(), all.end(), bpcm::index{0});
  CHECK(seen == all);  // a permutation
  std::size_t moved = 0;
  double dx = 0.0, dv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(ids[i]);
    moved += j != i;
    dx = std::max(dx, (sorted.particles.x[i] - plain.particles.x[j]).norm());
    dv = std::max(dv, (sorted.particles.v[i] - plain.particles.v[j]).norm());
    CHECK(sorted.particles.fixed[i] == plain.particles.fixed[j]);
  }
  CHECK(moved > n / 2);  // the shuffled store was really reordered
  MESSAGE(D, "D: ", n, " particles, ", sorted.sorts(), " sorts, max |dx| ", dx, ", |dv| ", dv);
  CHECK(dx < 1e-9);
  CHECK(dv < 1e-6);
  CHECK(sorted.contacts().size() == plain.contacts().size());
  CHECK(plain.contacts().size() > n);
  const double ke_plain = plain.particles.kinetic_energy();
  const double ke_sorted = sorted.particles.kinetic_energy();
  CHECK(std::abs(ke_sorted / ke_plain - 1.0) < 1e-9);
  // The shear histories moved with their contacts (mirrored where the bodies swapped): the same
  // total shear displacement.
  double shear_plain = 0.0, shear_sorted = 0.0;
  for (bpcm::index h = 0; h < plain.history().size(); ++h)
    shear_plain += plain.history().state(h).shear.norm();
  for (bpcm::index h = 0; h < sorted.history().size(); ++h)
    shear_sorted += sorted.history().state(h).shear.norm();
  CHECK(shear_plain > 0.0);
  CHECK(std::abs(shear_sorted / shear_plain - 1.0) < 1e-6);
}
}  // namespace

TEST_CASE("a spatially sorted run gives the same physics and tracks the particles (2D, 3D)") {
  check_sorted_run<2>();
  check_sorted_run<3>();
}

TEST_CASE("Morton order brings neighbours together in the store") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 40.0);
  std::vector<vec<3>> x(4000);
  for (auto& p : x) p = vec<3>(u(rng), u(rng), u(rng));
  const std::vector<bpcm::index> order = spatial_order<3>(x, 1.0);
  std::vector<bpcm::index> seen = order;
  std::sort(seen.begin(), seen.end());
  for (std::size_t i = 0; i < seen.size(); ++i) REQUIRE(seen[i] == bpcm::index(i));
  double before = 0.0, after = 0.0;
  for (std::size_t i = 1; i < x.size(); ++i) {
    before += (x[i] - x[i - 1]).norm();
    after +=
        (x[static_cast<std::size_t>(order[i])] - x[static_cast<std::size_t>(order[i - 1])]).norm();
  }
  MESSAGE("mean distance of store neighbours: ", before / 3999, " unsorted, ", after / 3999,
          " sorted");
  CHECK(after < 0.15 * before);
  // A sorted store stays as it is.
  std::vector<vec<3>> y;
  for (bpcm::index i : order) y.push_back(x[static_cast<std::size_t>(i)]);
  const std::vector<bpcm::index> again = spatial_order<3>(y, 1.0);
  for (std::size_t i = 0; i < again.size(); ++i) REQUIRE(again[i] == bpcm::index(i));
  CHECK_THROWS_AS(spatial_order<3>(x, 0.0), bpcm::error);
}

TEST_CASE("sorting keeps bonds: a bonded chain stays bonded through renumbering") {
  contact_material rock;
  rock.young = 1e7;
  rock.friction_deg = 30.0;
  rock.tensile = 1e6;
  rock.cohesion = 1e6;
  const int n = 12;
  auto run = [&](long sort_every) {
    dem_system<2, brittle_mohr_coulomb> sys;
    sys.set_contact(0, 0, brittle_mohr_coulomb::from(rock));
    // A chain stored from right to left: sorting reverses it, so every bond swaps its bodies
    // and its shear force must change sign with them.
    for (int i = n - 1; i >= 0; --i) sys.particles.add(vec<2>(0.2 * i, 0.0), 0.1, 2500.0);
    for (int i = 0; i + 1 < n; ++i) sys.bond(i, i + 1);
    sys.particles.v[0] = vec<2>(0.05, 0.02);  // the right end pulls and shears the chain
    sys.sort_every = sort_every;
    sys.set_time_step(1e-6, true);
    for (int s = 0; s < 400; ++s) sys.step();
    return sys;
  };
  const auto plain = run(0);
  const auto sorted = run(1);
  CHECK(sorted.sorts() >= 1);
  const auto ids = sorted.particle_ids();
  CHECK(ids.front() == n - 1);  // the store now runs left to right
  CHECK(sorted.history().size() == n - 1);
  for (bpcm::index h = 0; h < sorted.history().size(); ++h)
    CHECK(brittle_mohr_coulomb::intact<2>(sorted.history().state(h)));
  double dx = 0.0, moved = 0.0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto j = static_cast<std::size_t>(ids[i]);
    dx = std::max(dx, (sorted.particles.x[i] - plain.particles.x[j]).norm());
    moved =
        std::max(moved, (plain.particles.x[j] - vec<2>(0.2 * double(n - 1 - int(j)), 0.0)).norm());
  }
  CHECK(moved > 1e-5);
  CHECK(dx < 1e-6 * moved);
}
