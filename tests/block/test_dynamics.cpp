// Dynamic checks of the explicit block solver: P-wave arrival (docs/theory.md §3.4) and the
// uniaxial compressive strength of the softening Mohr–Coulomb blocks (docs/theory.md §3.2, paper
// Fig. 8), including the softening of the failed elements past the peak.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"
#include "scenes/uniaxial_compression.hpp"

namespace {

// Sanitized builds run the same cases on coarser meshes, so the suite stays fast there too.
#if defined(__SANITIZE_ADDRESS__)
constexpr int ucs_elements_2d = 200;
#else
constexpr int ucs_elements_2d = 400;
#endif

uniaxial::result ucs_run(uniaxial::options o) {
  if (o.dim == 2) return uniaxial::run<2>(o, [](const auto&, double, double, bool) {});
  return uniaxial::run<3>(o, [](const auto&, double, double, bool) {});
}

}  // namespace

TEST_CASE("elastic P-wave front arrives at L/c_p (plane strain bar with lateral rollers)") {
  const double youngs = 1e9, poisson = 0.25, rho = 2000.0, v0 = 0.1, length = 1.0;
  const auto moduli = bpcm::elastic_moduli::from_young_poisson(youngs, poisson);
  const double cp = std::sqrt(moduli.alpha1() / rho);
  CHECK(cp == bpcm::test::rel(774.6).epsilon(1e-4));  // docs/theory.md §3.4 example
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> sys;
  const int nx = 200, ny = 2;
  sys.add_body(bpcm::structured_rectangle({0, 0}, {length, 0.01}, nx, ny), {rho, {moduli}});
  const auto rollers = bpcm::select_nodes(
      sys.nodes, [](const bpcm::vec<2>& x) { return x.y() < 1e-9 || x.y() > 0.01 - 1e-9; });
  const auto left =
      bpcm::select_nodes(sys.nodes, [](const bpcm::vec<2>& x) { return x.x() < 1e-9; });
  bpcm::prescribe_component(sys.nodes, rollers, 1, 0.0);
  bpcm::prescribe_component(sys.nodes, left, 0, v0);  // a velocity step at x = 0
  // Station: the elements of the column that contains x = 0.6 m.
  const double station = 0.6;
  std::vector<bpcm::index> probe;
  for (bpcm::index e = 0; e < sys.elements.size(); ++e) {
    double xc = 0.0;
    for (auto id : sys.elements.nodes[e]) xc += sys.nodes.x0[id].x() / 3.0;
    if (std::abs(xc - station) < 0.5 * length / nx) probe.push_back(e);
  }
  REQUIRE(probe.size() == 2 * ny);
  const double dt = 0.8 * sys.critical_time_step();
  const double amplitude = rho * cp * v0;  // compression: σxx = −ρ c_p v0
  double arrival = -1.0, previous = 0.0;
  std::vector<double> plateau;
  const double expected = station / cp;
  while (sys.time < 1.5 * expected) {
    sys.step(dt);
    double s = 0.0;
    for (auto e : probe) s += -sys.elements.stress[e][bpcm::voigt_slot::xx] / probe.size();
    if (arrival < 0.0 && s >= 0.5 * amplitude)  // linear interpolation of the half-amplitude time
      arrival = sys.time - dt * (s - 0.5 * amplitude) / (s - previous);
    if (sys.time > 1.2 * expected) plateau.push_back(s);
    previous = s;
  }
  REQUIRE(arrival > 0.0);
  MESSAGE("arrival ", arrival, " s, expected ", expected, " s");
  CHECK(std::abs(arrival - expected) <= 0.02 * expected);
  double mean = 0.0;
  for (double s : plateau) mean += s / plateau.size();
  CHECK(mean == bpcm::test::rel(amplitude).epsilon(0.05));  // stress amplitude ρ c_p v0
}

TEST_CASE("UCS peak: paper parameters in 2D (14.49 MPa)") {
  uniaxial::options o;  // E = 30 GPa, ν = 0.25, c = 3 MPa, σt = 1 MPa, φ = 45°, ψ = 10°
  o.elements = ucs_elements_2d;
  const auto r = ucs_run(o);
  CHECK(r.analytical_peak == bpcm::test::rel(14.4853e6).epsilon(1e-5));
  MESSAGE("peak ", r.peak_stress, " Pa on ", r.elements, " tri3, analytical ", r.analytical_peak);
  CHECK(std::abs(r.peak_stress / r.analytical_peak - 1.0) <= 0.02);
  CHECK(r.stress.back() < 0.5 * r.peak_stress);  // it does fail and soften
}

TEST_CASE("UCS peak: other (c, phi) pairs in 2D") {
  struct pair {
    double c, phi, psi, ucs;
  };
  // 2c tan(45° + φ/2): docs/theory.md §3.2 gives 3.4641 MPa for c = 1 MPa, φ = 30°; φ = 0 is 2c.
  for (const pair& p : {pair{1e6, 30.0, 5.0, 3.4641e6}, pair{2e6, 0.0, 0.0, 4e6}}) {
    uniaxial::options o;
    o.cohesion = p.c;
    o.friction_deg = p.phi;
    o.dilation_deg = p.psi;
    o.tension = 0.5e6;
    o.elements = ucs_elements_2d;
    const auto r = ucs_run(o);
    CHECK(r.analytical_peak == bpcm::test::rel(p.ucs).epsilon(1e-4));
    MESSAGE("c = ", p.c, ", phi = ", p.phi, ": peak ", r.peak_stress, " Pa, analytical ",
            r.analytical_peak);
    CHECK(std::abs(r.peak_stress / r.analytical_peak - 1.0) <= 0.02);
  }
}

TEST_CASE("UCS peak: paper parameters in 3D (tet4)") {
  uniaxial::options o;
  o.dim = 3;
  o.elements = 96;  // 2 × 2 × 4 hexahedra of 6 tetrahedra
  const auto r = ucs_run(o);
  CHECK(r.elements == 96);
  MESSAGE("peak ", r.peak_stress, " Pa on ", r.elements, " tet4, analytical ", r.analytical_peak);
  CHECK(std::abs(r.peak_stress / r.analytical_peak - 1.0) <= 0.05);
}

TEST_CASE("softening: past the peak c and sigma_t of the failed elements fall to zero") {
  uniaxial::options o;
  o.elements = ucs_elements_2d;
  o.stop_fraction = 0.05;
  using law = uniaxial::law;
  const double c0 = o.cohesion, eu = o.ultimate_shear_strain;
  const double tan_phi = std::tan(o.friction_deg * std::numbers::pi / 180.0);
  double peak = 0.0;
  bool past_peak = false;
  int checked_samples = 0;
  std::vector<double> last_c;
  int zero_c = 0, zero_t = 0, failed = 0;
  uniaxial::run<2>(o, [&](const auto& sys, double, double stress, bool last) {
    peak = std::max(peak, stress);
    if (stress < 0.9 * peak) past_peak = true;
    const auto n = sys.elements.size();
    if (last_c.empty()) last_c.assign(n, c0);
    if (!past_peak) return;
    ++checked_samples;
    zero_c = zero_t = failed = 0;
    int recovered = 0, off_line = 0, above_apex = 0, failed_unsoftened = 0;
    for (bpcm::index e = 0; e < n; ++e) {
      const auto& s = sys.elements.state[e];
      const double c = sys.cohesion(e), t = sys.tensile_strength(e);
      recovered += c > last_c[e];  // softening only: c never recovers
      last_c[e] = c;
      // Eq. 14: c falls linearly with κs to zero at the ultimate plastic strain.
      off_line += std::abs(c - c0 * (1.0 - std::min(1.0, s.kappa_s / eu))) > 1e-9 * c0;
      above_apex += t > c / tan_phi + 1e-9;  // σt capped at the apex c/tan φ
      if (s.flags & law::shear_past) {
        ++failed;
        failed_unsoftened += !(c < c0);
      }
      if (c == 0.0) ++zero_c;
      if (t == 0.0) ++zero_t;
    }
    CHECK(recovered == 0);
    CHECK(off_line == 0);
    CHECK(above_apex == 0);
    CHECK(failed_unsoftened == 0);
    if (last) {
      MESSAGE(failed, " elements yielded, ", zero_c, " reached c = 0, ", zero_t,
              " reached sigma_t = 0");
    }
  });
  CHECK(checked_samples > 0);
  CHECK(failed > 0);
  CHECK(zero_c > 0);        // elements of the band reached the ultimate plastic strain: c = 0 ...
  CHECK(zero_t >= zero_c);  // ... and with it σt = 0 (cap c/tan φ)
}

TEST_CASE("element viscosity: the fundamental mode decays with ζ = β ω/2, rigid motion is free") {
  // A fixed–free plane-strain bar with lateral rollers vibrating in its first axial mode: the
  // viscous stress β M ε̇ is then exactly Rayleigh damping C = β K (docs/coupling.md, "Element
  // damping"), so the mode decays with ζ1 = β ω1/2, β = ξ h/c_p, h the elements' smallest
  // altitude (dx dy/√(dx² + dy²) for these right triangles).
  const double youngs = 1e9, poisson = 0.25, rho = 2000.0, length = 1.0, width = 0.05, xi = 0.5;
  const auto moduli = bpcm::elastic_moduli::from_young_poisson(youngs, poisson);
  const double cp = std::sqrt(moduli.alpha1() / rho);
  const int nx = 20;
  const double dx = length / nx, h = dx * width / std::hypot(dx, width);
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> sys;
  bpcm::block_material<bpcm::linear_elastic> mat{rho, {moduli}};
  mat.damping_ratio = xi;
  sys.add_body(bpcm::structured_rectangle({0, 0}, {length, width}, nx, 1), mat);
  bpcm::prescribe_component(
      sys.nodes, bpcm::select_nodes(sys.nodes, [](const auto&) { return true; }), 1, 0.0);
  bpcm::prescribe_component(
      sys.nodes, bpcm::select_nodes(sys.nodes, [](const bpcm::vec<2>& x) { return x.x() < 1e-9; }),
      0, 0.0);
  const double pi = std::numbers::pi;
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i)
    if (sys.nodes.x[i].x() > 1e-9) sys.nodes.v[i].x() = 0.1 * std::sin(pi * sys.nodes.x[i].x() / 2);
  const double dt = 0.5 * sys.critical_time_step();
  // Peaks of the free end's displacement.
  bpcm::index tip = 0;
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i)
    if (sys.nodes.x[i].x() > sys.nodes.x[tip].x()) tip = i;
  std::vector<double> peak_u, peak_t;
  double u1 = 0.0, u2 = 0.0;
  const double period = 4.0 * length / cp;
  while (sys.time < 8.0 * period) {
    sys.step(dt);
    const double u = sys.nodes.x[tip].x() - sys.nodes.x0[tip].x();
    if (u2 > 0.0 && u1 > u2 && u1 > u) peak_u.push_back(u1), peak_t.push_back(sys.time - dt);
    u2 = u1;
    u1 = u;
  }
  REQUIRE(peak_u.size() >= 6);
  const std::size_t n = peak_u.size() - 1;
  const double omega = 2.0 * pi * static_cast<double>(n) / (peak_t[n] - peak_t[0]);
  const double decrement = std::log(peak_u[0] / peak_u[n]) / static_cast<double>(n);
  const double zeta = decrement / std::sqrt(4.0 * pi * pi + decrement * decrement);
  const double expected = 0.5 * xi * h / cp * omega;
  MESSAGE("ω1 = ", omega, " rad/s (continuum π c_p/2L = ", pi * cp / 2, "), ζ1 = ", zeta,
          ", β ω1/2 = ", expected);
  CHECK(zeta == bpcm::test::rel(expected).epsilon(0.05));

  // Rigid translation: no strain rate, no viscous force.
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> free;
  free.add_body(bpcm::structured_rectangle({0, 0}, {1, 1}, 4, 4), mat);
  for (auto& v : free.nodes.v) v = bpcm::vec<2>(0.3, -0.2);
  for (int s = 0; s < 1000; ++s) free.step(0.5 * free.critical_time_step());
  for (const auto& v : free.nodes.v) CHECK((v - bpcm::vec<2>(0.3, -0.2)).norm() < 1e-12);
}
