// Every branch of the narrow-phase kernels (paper Eqs. 1–10) against hand-computed values.
#include <doctest/doctest.h>

#include <bpcm/geometry/narrow_phase.hpp>
#include <cmath>

#include "scene.hpp"

using namespace bpcm;
using doctest::Approx;

TEST_CASE("particle-point (Eq. 1): distance, normal, tolerance") {
  const auto hit = particle_point<2>({3, 4}, 6.0, {0, 0});
  REQUIRE(hit);
  CHECK(hit->gap == Approx(-1.0));  // d = 5, R = 6
  CHECK(hit->normal.x() == Approx(0.6));
  CHECK(hit->normal.y() == Approx(0.8));
  CHECK(hit->kind == feature_kind::point);
  CHECK(hit->weights[0] == 1.0);
  CHECK_FALSE(particle_point<2>({3, 4}, 4.9, {0, 0}));
  const auto tol_hit = particle_point<2>({3, 4}, 4.9, {0, 0}, 0.2);  // Eq. 2: d ≤ R + tol
  REQUIRE(tol_hit);
  CHECK(tol_hit->gap == Approx(0.1));
}

TEST_CASE("particle-point: centre exactly on the vertex takes the fallback normal") {
  const auto hit = particle_point<3>({1, 2, 3}, 0.5, {1, 2, 3}, 0.0, {0, 0, 1});
  REQUIRE(hit);
  CHECK(hit->gap == Approx(-0.5));
  CHECK(hit->normal == vec<3>(0, 0, 1));
  const auto msg = scene::error_of([] { (void)particle_point<3>({1, 2, 3}, 0.5, {1, 2, 3}); });
  CHECK(msg.rfind("bpcm: ", 0) == 0);
  CHECK(msg.find("coincides with a block vertex") != std::string::npos);
}

TEST_CASE("particle-edge (Eqs. 3-5): interior projection, weights, ends belong to vertices") {
  const vec<2> a(0, 0), b(4, 0);
  const auto hit = particle_edge<2>({1, 0.5}, 1.0, a, b);
  REQUIRE(hit);
  CHECK(hit->gap == Approx(-0.5));
  CHECK(hit->normal.y() == Approx(1.0));
  CHECK(hit->point.x() == Approx(1.0));
  CHECK(hit->weights[0] == Approx(0.75));  // w_i = d_jk / d_ij = 3/4
  CHECK(hit->weights[1] == Approx(0.25));  // w_j = d_ik / d_ij = 1/4
  // Projection exactly on the end b (t = 1): not the edge's (Eq. 4 is strict) but the vertex's.
  CHECK_FALSE(particle_edge<2>({4, 0.5}, 1.0, a, b));
  const auto end = particle_facet<2>({4, 0.5}, 1.0, {a, b});
  REQUIRE(end);
  CHECK(end->kind == feature_kind::point);
  CHECK(end->local[0] == 1);
  CHECK(end->gap == Approx(-0.5));
  // Beyond the end: the vertex, with a radial normal.
  const auto beyond = particle_facet<2>({5, 0}, 1.5, {a, b});
  REQUIRE(beyond);
  CHECK(beyond->kind == feature_kind::point);
  CHECK(beyond->gap == Approx(-0.5));
  CHECK(beyond->normal.x() == Approx(1.0));
  // In 3D the same edge, off-plane.
  const auto e3 = particle_edge<3>({1, 0.3, 0.4}, 1.0, {0, 0, 0}, {2, 0, 0});
  REQUIRE(e3);
  CHECK(e3->gap == Approx(-0.5));
  CHECK(e3->normal.y() == Approx(0.6));
  CHECK(e3->normal.z() == Approx(0.8));
  CHECK(e3->weights[0] == Approx(0.5));
}

TEST_CASE("particle-edge: centre on the edge takes the fallback (outward) normal") {
  const auto hit = particle_edge<3>({1, 0, 0}, 0.5, {0, 0, 0}, {2, 0, 0}, 0.0, {0, 0, 1});
  REQUIRE(hit);
  CHECK(hit->normal == vec<3>(0, 0, 1));
  CHECK(hit->gap == Approx(-0.5));
  // Through particle_facet: the face test fails (the projection is on the border, w_c = 0),
  // the edge owns the location and uses the facet's outward normal.
  const auto f = particle_facet<3>(
      {1, 0, 0}, 0.5, {vec<3>(0, 0, 0), vec<3>(2, 0, 0), vec<3>(0, 2, 0)}, 0.0, {0, 0, 1});
  REQUIRE(f);
  CHECK(f->kind == feature_kind::edge);
  CHECK(f->normal == vec<3>(0, 0, 1));
}

TEST_CASE("particle-face (Eqs. 6-10): interior, edge and vertex regions of a triangle") {
  const std::array<vec<3>, 3> tri{vec<3>(0, 0, 0), vec<3>(2, 0, 0), vec<3>(0, 2, 0)};
  const auto face = particle_face({0.5, 0.5, 0.3}, 0.5, tri[0], tri[1], tri[2]);
  REQUIRE(face);
  CHECK(face->gap == Approx(-0.2));  // d = 0.3 (Eq. 6)
  CHECK(face->normal.z() == Approx(1.0));
  CHECK(face->point.x() == Approx(0.5));  // m (Eq. 8)
  CHECK(face->point.z() == Approx(0.0));
  CHECK(face->weights[0] == Approx(0.5));  // barycentric coordinates of m
  CHECK(face->weights[1] == Approx(0.25));
  CHECK(face->weights[2] == Approx(0.25));
  // Below the face: |d| is used and the normal points down, towards the centre.
  const auto below = particle_face({0.5, 0.5, -0.3}, 0.5, tri[0], tri[1], tri[2]);
  REQUIRE(below);
  CHECK(below->normal.z() == Approx(-1.0));
  // Outside the triangle (J_ijk = 0): the face kernel misses, particle_facet finds edge ab.
  CHECK_FALSE(particle_face({1, -0.3, 0.2}, 0.5, tri[0], tri[1], tri[2]));
  const auto edge = particle_facet<3>({1, -0.3, 0.2}, 0.5, tri);
  REQUIRE(edge);
  CHECK(edge->kind == feature_kind::edge);
  CHECK(edge->local[0] == 0);
  CHECK(edge->local[1] == 1);
  CHECK(edge->gap == Approx(std::sqrt(0.13) - 0.5));
  CHECK(edge->weights[0] == Approx(0.5));
  CHECK(edge->weights[1] == Approx(0.5));
  // Beyond vertex a: the vertex.
  const auto vertex = particle_facet<3>({-0.3, -0.4, 0}, 1.0, tri);
  REQUIRE(vertex);
  CHECK(vertex->kind == feature_kind::point);
  CHECK(vertex->local[0] == 0);
  CHECK(vertex->gap == Approx(-0.5));
  CHECK(vertex->normal.x() == Approx(-0.6));
  // The hypotenuse edge bc (local 1, 2), weights split by the projection.
  const auto hyp = particle_facet<3>({1.5, 1.5, 0}, 1.0, tri);
  REQUIRE(hyp);
  CHECK(hyp->kind == feature_kind::edge);
  CHECK(hyp->local[0] == 1);
  CHECK(hyp->local[1] == 2);
  CHECK(hyp->gap == Approx(std::sqrt(0.5) - 1.0));
  CHECK(hyp->weights[0] == Approx(0.5));
  // The contact point is reproduced by the weights (force and moment conservation).
  for (const auto& h : {*face, *edge, *vertex, *hyp}) {
    vec<3> p = vec<3>::Zero();
    for (int k = 0; k < h.node_count; ++k) p += h.weights[k] * tri[h.local[k]];
    CHECK((p - h.point).norm() < 1e-12);
  }
}

TEST_CASE("degenerate features and bad particles are rejected with a bpcm: message") {
  auto starts = [](const std::string& m) { return m.rfind("bpcm: ", 0) == 0; };
  const auto edge = scene::error_of([] { (void)particle_edge<2>({0, 1}, 1.0, {1, 1}, {1, 1}); });
  CHECK(starts(edge));
  CHECK(edge.find("degenerate block edge") != std::string::npos);
  const auto face = scene::error_of([] {
    (void)particle_face({0, 0, 1}, 1.0, {0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  });
  CHECK(starts(face));
  CHECK(face.find("degenerate block face") != std::string::npos);
  const auto radius = scene::error_of([] { (void)particle_point<2>({0, 0}, -1.0, {0, 0}); });
  CHECK(starts(radius));
  CHECK(radius.find("-1") != std::string::npos);
  const auto tol = scene::error_of([] { (void)particle_point<2>({0, 0}, 1.0, {0, 0}, -0.5); });
  CHECK(tol.find("tolerance") != std::string::npos);
}

TEST_CASE("particle-particle: overlap, normal from a to b, contact point mid-overlap") {
  const auto hit = particle_particle<2>({0, 0}, 1.0, {3, 0}, 2.5);
  REQUIRE(hit);
  CHECK(hit->gap == Approx(-0.5));
  CHECK(hit->normal.x() == Approx(1.0));
  CHECK(hit->point.x() == Approx(0.75));
  CHECK_FALSE(particle_particle<3>({0, 0, 0}, 1.0, {0, 0, 3.1}, 2.0));
  CHECK(particle_particle<3>({0, 0, 0}, 1.0, {0, 0, 3.1}, 2.0, 0.1));
  const auto msg = scene::error_of([] { (void)particle_particle<2>({1, 1}, 1.0, {1, 1}, 1.0); });
  CHECK(msg.find("coincident centres") != std::string::npos);
}
