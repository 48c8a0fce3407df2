// Sliding and rolling particle on a fixed slope (seed paper Figs. 5–7, docs/theory.md §3.1).
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "scenes/sliding_case.hpp"

namespace {

sliding::options make(int dim, double phi, bool rotation, double duration = 2.0) {
  sliding::options o;
  o.dim = dim;
  o.friction_deg = phi;
  o.rotation = rotation;
  o.duration = duration;
  return o;
}

sliding::result run(const sliding::options& o) {
  return o.dim == 2 ? sliding::run<2>(o) : sliding::run<3>(o);
}

}  // namespace

TEST_CASE("sliding without rotation follows s = ½ g (sinθ − cosθ tanφ) t² (Eq. 31)") {
  for (int dim : {2, 3})
    for (double phi : {0.0, 10.0, 20.0}) {
      CAPTURE(dim);
      CAPTURE(phi);
      const auto o = make(dim, phi, false);
      const auto r = run(o);
      for (double t : {1.0, 2.0}) {
        const auto& s = sliding::at(r, t);
        CAPTURE(t);
        const double err = std::abs(s.s - s.s_analytic) / s.s_analytic;
        MESSAGE("dim ", dim, " phi ", phi, " t ", s.t, " s ", s.s, " s_a ", s.s_analytic,
                " rel.err ", err);
        CHECK(err < 1e-2);
      }
      CHECK(std::abs(r.samples.back().omega) == 0.0);  // rotation locked
    }
}

TEST_CASE("a particle without rotation stays put when the friction angle reaches the slope") {
  for (int dim : {2, 3})
    for (double phi : {30.0, 40.0}) {
      CAPTURE(dim);
      CAPTURE(phi);
      const auto r = run(make(dim, phi, false));
      MESSAGE("dim ", dim, " phi ", phi, " s(2 s) ", r.samples.back().s);
      CHECK(std::abs(r.samples.back().s) < 1e-3);
    }
}

TEST_CASE("with rotation: rolling at g sinθ/(1+k) above the threshold, slip-roll below it") {
  for (int dim : {2, 3})
    for (double phi : {0.0, 5.0, 20.0, 30.0, 40.0}) {
      CAPTURE(dim);
      CAPTURE(phi);
      const auto o = make(dim, phi, true);
      const auto exact = sliding::solution(o);
      const auto r = run(o);
      const auto& end = r.samples.back();
      const double a = 2.0 * end.s / (end.t * end.t);
      const double alpha = end.omega / end.t;
      MESSAGE("dim ", dim, " phi ", phi, std::string(exact.rolling ? " rolling" : " slipping"),
              " a ", a, " a_exact ", exact.a, " alpha ", alpha, " alpha_exact ", exact.alpha, " v ",
              end.v, " omega R ", end.omega * o.radius);
      CHECK(std::abs(a - exact.a) < 1e-2 * exact.a);
      if (exact.alpha > 0.0) {
        CHECK(std::abs(alpha - exact.alpha) < 1e-2 * exact.alpha);
      } else {
        CHECK(std::abs(end.omega) < 1e-9);  // φ = 0: no moment about the centre
      }
      if (exact.rolling) CHECK(std::abs(end.v - end.omega * o.radius) < 1e-2 * end.v);
    }
  // The thresholds of docs/theory.md §3.1: disc tanφ ≥ tanθ/3, sphere tanφ ≥ 2 tanθ/7.
  CHECK(sliding::solution(make(2, 11.0, true)).rolling);
  CHECK_FALSE(sliding::solution(make(2, 10.8, true)).rolling);
  CHECK(sliding::solution(make(3, 9.4, true)).rolling);
  CHECK_FALSE(sliding::solution(make(3, 9.3, true)).rolling);
}
