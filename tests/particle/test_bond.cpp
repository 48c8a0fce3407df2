// Bonded contacts of the brittle Mohr–Coulomb law (Eqs. 19–21): tensile and shear failure of a
// bonded pair, no tension once broken, and a free bonded pair that holds or breaks.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <bpcm/law.hpp>
#include <bpcm/solve.hpp>
#include <cmath>
#include <numbers>

using namespace bpcm;

namespace {

contact_material bond_rock() {
  contact_material m;
  m.young = 1e9;
  m.poisson = 0.25;
  m.friction_deg = 30.0;
  m.tensile = 1e6;
  m.cohesion = 2e6;
  return m;
}

template <int D>
using bmc_system = dem_system<D, brittle_mohr_coulomb>;

/// Particles 0 (held at the origin) and 1 (held at 2R along x), bonded, both of radius 0.1.
template <int D>
void bonded_pair(bmc_system<D>& sys) {
  vec<D> xb = vec<D>::Zero();
  xb[0] = 0.2;
  sys.particles.add(vec<D>::Zero(), 0.1, 2500.0);
  sys.particles.add(xb, 0.1, 2500.0);
  sys.particles.prescribe(0, vec<D>::Zero());
  sys.particles.prescribe(1, vec<D>::Zero());
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(bond_rock()));
  sys.bond(0, 1);
  sys.set_time_step(1e-4);
}

template <int D>
vec<D> along(int axis, double value) {
  vec<D> v = vec<D>::Zero();
  v[axis] = value;
  return v;
}

template <int D>
bool intact(const bmc_system<D>& sys) {
  return sys.history().size() > 0 && brittle_mohr_coulomb::intact<D>(sys.history().state(0));
}

template <int D>
void check_tension() {
  bmc_system<D> sys;
  bonded_pair(sys);
  const double area = particle_particle_area<D>(0.1, 0.1);
  const double strength = bond_rock().tensile * area;
  sys.particles.prescribe(1, along<D>(0, 0.01));
  double most_tensile = 0.0;
  int break_step = -1;
  for (int s = 0; s < 600; ++s) {
    sys.step();
    if (!sys.contact_forces().empty())
      most_tensile = std::min(most_tensile, sys.contact_forces()[0].normal);
    if (break_step < 0 && !intact(sys)) break_step = s;
  }
  REQUIRE(break_step > 0);
  MESSAGE(D, "D bond: tensile peak ", -most_tensile, " N, T·A_eq ", strength, " N, broke at step ",
          break_step);
  CHECK(std::abs(-most_tensile - strength) < 1e-2 * strength);
  // It held across the opening gap: the displacement at failure is T·A_eq/K_n ≈ T D/E.
  const double opening = 0.01 * 1e-4 * break_step;
  CHECK(opening == bpcm::test::rel(bond_rock().tensile * 0.2 / bond_rock().young).epsilon(0.02));
  CHECK(sys.contacts().empty());  // broken and apart: no contact left
  // Push back into contact, then pull apart again: compression, but never tension.
  sys.particles.prescribe(1, along<D>(0, -0.01));
  double least = 0.0, most = 0.0;
  for (int s = 0; s < 1200; ++s) {
    if (s == 800) sys.particles.prescribe(1, along<D>(0, 0.01));
    sys.step();
    for (const auto& f : sys.contact_forces()) {
      least = std::min(least, f.normal);
      most = std::max(most, f.normal);
    }
  }
  CHECK(most > 0.1 * strength);  // it was pressed together
  CHECK(least >= 0.0);           // and never pulled
}

template <int D>
void check_shear() {
  bmc_system<D> sys;
  bonded_pair(sys);
  const auto rock = bond_rock();
  const double area = particle_particle_area<D>(0.1, 0.1);
  const double tan_phi = std::tan(rock.friction_deg * std::numbers::pi / 180.0);
  // Press the pair together, then shear it at constant normal position.
  sys.particles.prescribe(1, along<D>(0, -0.01));
  for (int s = 0; s < 100; ++s) sys.step();
  const double fn0 = sys.contact_forces()[0].normal;
  REQUIRE(fn0 > 0.0);
  sys.particles.prescribe(1, along<D>(1, 0.01));
  double peak = 0.0, limit_at_peak = 0.0;
  int break_step = -1;
  for (int s = 0; s < 3000 && break_step < 0; ++s) {
    sys.step();
    const auto& f = sys.contact_forces()[0];
    const vec<D> n = sys.contacts()[0].normal;
    const double fs = (f.force - f.normal * n).norm();
    if (fs > peak) {
      peak = fs;
      limit_at_peak = rock.cohesion * area + f.normal * tan_phi;
    }
    if (!intact(sys)) break_step = s;
  }
  REQUIRE(break_step > 0);
  MESSAGE(D, "D bond: shear peak ", peak, " N, C·A_eq + Fn tanφ ", limit_at_peak,
          " N (Fn at start ", fn0, " N)");
  CHECK(std::abs(peak - limit_at_peak) < 1e-2 * limit_at_peak);
  // After failure: pure Coulomb friction on the (compressed) contact.
  for (int s = 0; s < 20; ++s) sys.step();
  const auto& f = sys.contact_forces()[0];
  const vec<D> n = sys.contacts()[0].normal;
  CHECK((f.force - f.normal * n).norm() == bpcm::test::rel(f.normal * tan_phi).epsilon(1e-9));
  // and no tension when pulled apart
  sys.particles.prescribe(1, along<D>(0, 0.01));
  double least = 1.0;
  for (int s = 0; s < 400; ++s) {
    sys.step();
    for (const auto& c : sys.contact_forces()) least = std::min(least, c.normal);
  }
  CHECK(least >= 0.0);
  CHECK(sys.contacts().empty());
}

/// Two free bonded particles moving apart at v0: below v_crit = T A/√(K_n m*) the bond holds and
/// the pair oscillates; above it, the bond breaks and the pair separates at √(v0² − v_crit²)
/// (the spring energy at failure is released into the broken bond, not into motion).
template <int D>
double free_pair(double v_ratio, bool& broke) {
  bmc_system<D> sys;
  vec<D> xb = vec<D>::Zero();
  xb[0] = 0.2;
  sys.particles.add(vec<D>::Zero(), 0.1, 2500.0);
  sys.particles.add(xb, 0.1, 2500.0);
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(bond_rock()));
  sys.bond(0, 1);
  const double m = sys.particles.m[0], mstar = 0.5 * m;
  const double area = particle_particle_area<D>(0.1, 0.1);
  const double kn = bond_rock().young * area / 0.2;
  const double v_crit = bond_rock().tensile * area / std::sqrt(kn * mstar);
  const double v0 = v_ratio * v_crit;
  sys.particles.v[0][0] = -0.5 * v0;
  sys.particles.v[1][0] = 0.5 * v0;
  const double period = 2.0 * std::numbers::pi * std::sqrt(mstar / kn);
  sys.set_time_step(period / 2000.0);
  for (int s = 0; s < 4000; ++s) sys.step();
  broke = !intact(sys);
  return (sys.particles.v[1][0] - sys.particles.v[0][0]) / v_crit;
}

}  // namespace

TEST_CASE("a bonded pair pulled apart breaks at T·A_eq and carries no tension afterwards") {
  check_tension<2>();
  check_tension<3>();
}

TEST_CASE("a bonded pair sheared breaks at C·A_eq + Fn tanφ, then slides with Coulomb friction") {
  check_shear<2>();
  check_shear<3>();
}

TEST_CASE("a free bonded pair holds below its strength and breaks above it") {
  bool broke = true;
  const double held = free_pair<2>(0.5, broke);
  CHECK_FALSE(broke);
  CHECK(std::abs(held) <= 0.5 * (1.0 + 1e-3));  // still oscillating within the initial speed
  const double flying = free_pair<3>(2.0, broke);
  CHECK(broke);
  MESSAGE("separation speed after failure ", flying, " v_crit, expected ", std::sqrt(3.0));
  CHECK(flying == bpcm::test::rel(std::sqrt(3.0)).epsilon(1e-2));
}

TEST_CASE("bonding needs two existing, distinct particles and contact parameters") {
  bmc_system<2> sys;
  sys.particles.add(vec<2>(0, 0), 0.1, 2500.0);
  sys.particles.add(vec<2>(0.2, 0), 0.1, 2500.0);
  CHECK_THROWS_WITH_AS(sys.bond(0, 1), doctest::Contains("no contact parameters"), bpcm::error);
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(bond_rock()));
  CHECK_THROWS_AS(sys.bond(0, 0), bpcm::error);
  CHECK_THROWS_AS(sys.bond(0, 5), bpcm::error);
  CHECK_NOTHROW(sys.bond(1, 0));
  CHECK(sys.history().size() == 1);
}

namespace {
/// Positions of a free bonded triangle of discs, spinning and vibrating, after `steps` steps of
/// dt, or with `change`, steps/2 of dt and steps of dt/2 (the same end time).
std::vector<vec<2>> bonded_triangle_run(double dt, int steps, bool change) {
  bmc_system<2> sys;
  contact_material m = bond_rock();
  m.tensile = m.cohesion = 1e12;  // holds: no contact opens or closes
  sys.set_contact(0, 0, brittle_mohr_coulomb::from(m));
  const double s = 0.2;
  sys.particles.add(vec<2>(0, 0), 0.1, 2500.0);
  sys.particles.add(vec<2>(s, 0), 0.1, 2500.0);
  sys.particles.add(vec<2>(0.5 * s, 0.5 * std::sqrt(3.0) * s), 0.1, 2500.0);
  sys.bond(0, 1), sys.bond(1, 2), sys.bond(0, 2);
  sys.particles.v[0] = vec<2>(-0.3, 0.1);
  sys.particles.v[1] = vec<2>(0.2, -0.2);
  sys.particles.v[2] = vec<2>(0.1, 0.4);
  sys.particles.w[1] = 5.0;
  sys.set_time_step(dt);
  if (!change) {
    for (int k = 0; k < steps; ++k) sys.step();
  } else {
    for (int k = 0; k < steps / 2; ++k) sys.step();
    sys.set_time_step(0.5 * dt);
    for (int k = 0; k < steps; ++k) sys.step();
  }
  return sys.particles.x;
}
}  // namespace

TEST_CASE("dem_system: a run whose time step changes part-way is second-order accurate") {
  // The variable-step central difference of dem_system::step_with (docs/theory.md §2.2).
  bmc_system<2> probe;
  probe.set_contact(0, 0, brittle_mohr_coulomb::from(bond_rock()));
  probe.particles.add(vec<2>(0, 0), 0.1, 2500.0);
  probe.particles.add(vec<2>(0.2, 0), 0.1, 2500.0);
  probe.bond(0, 1);
  const double dt = 0.25 * probe.critical_time_step();
  std::array<double, 3> diff{};
  for (int level = 0; level < 3; ++level) {
    const double h = dt / (1 << level);
    const int steps = 400 << level;
    const auto a = bonded_triangle_run(h, steps, false), b = bonded_triangle_run(h, steps, true);
    for (std::size_t i = 0; i < a.size(); ++i)
      diff[level] = std::max(diff[level], (a[i] - b[i]).norm());
  }
  MESSAGE("dem_system step change against constant step: ", diff[0], ", ", diff[1], ", ", diff[2],
          " m at dt, dt/2, dt/4: ratios ", diff[0] / diff[1], ", ", diff[1] / diff[2]);
  CHECK(diff[0] > 0.0);
  CHECK(diff[0] / diff[1] > 3.0);
  CHECK(diff[1] / diff[2] > 3.0);
}
