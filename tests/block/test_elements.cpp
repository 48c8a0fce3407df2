// Element kinematics, patch tests and mesh validation for tri3 and tet4 (docs/theory.md §2.1–2.3).
#include <doctest/doctest.h>

#include "support.hpp"

#include "approx.hpp"

#include <cmath>
#include <random>
#include <string>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"

namespace {

using bpcm::test::message_of;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Moves interior nodes by up to a fifth of the spacing so the patch is irregular.
template <int D>
void jitter_interior(bpcm::simplex_mesh<D>& m, double spacing, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2 * spacing, 0.2 * spacing);
  bpcm::aabb<D> box;
  for (const auto& p : m.nodes) box.expand(p);
  for (auto& p : m.nodes) {
    const bool boundary =
        ((p - box.lo).array().abs() < 1e-12).any() || ((p - box.hi).array().abs() < 1e-12).any();
    if (!boundary)
      for (int k = 0; k < D; ++k) p[k] += u(rng);
  }
}

bpcm::block_material<bpcm::linear_elastic> rock() {
  return {2500.0, {bpcm::elastic_moduli::from_young_poisson(30e9, 0.25)}};
}

/// Patch test: nodal velocities of a linear field v = A x + b over one unit time step give the
/// exact constant strain in every element, and internal forces that cancel at every interior
/// node. The step takes the velocity gradient on the midpoint configuration x − ½Δt v, on which
/// the same field has the gradient Ã = A (I − ½AΔt)⁻¹: the strain is sym(Ã), the stress D:sym(Ã).
template <class E>
void patch_test(bpcm::simplex_mesh<E::dim> mesh) {
  constexpr int D = E::dim;
  bpcm::block_system<E, bpcm::linear_elastic> sys;
  sys.add_body(mesh, rock());
  bpcm::mat<D> a;
  bpcm::vec<D> b;
  if constexpr (D == 2) {
    a << 1.0e-4, 3.0e-5, -2.0e-5, -2.5e-4;
    b << 1e-3, -2e-3;
  } else {
    a << 1.0e-4, 3.0e-5, 1.0e-5, -2.0e-5, -2.5e-4, 4.0e-5, 2.0e-5, -3.0e-5, 1.5e-4;
    b << 1e-3, -2e-3, 5e-4;
  }
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i) sys.nodes.v[i] = a * sys.nodes.x[i] + b;
  sys.clear_forces();
  sys.add_internal_forces(1.0);
  const bpcm::mat<D> a_mid = a * (bpcm::mat<D>::Identity() - 0.5 * a).inverse();
  const bpcm::voigt strain = bpcm::strain_voigt(bpcm::embed3<D>(0.5 * (a_mid + a_mid.transpose())));
  const bpcm::voigt strain_end = bpcm::strain_voigt(bpcm::embed3<D>(0.5 * (a + a.transpose())));
  // The step adds the increment on the midpoint configuration and turns it the second half of
  // the step's rotation, to the end configuration: by half the angle of the Cayley transform Q
  // of ½W̃Δt (W̃ the skew part of Ã), taken here from Q's angle and axis.
  const bpcm::voigt stress = [&] {
    const bpcm::voigt mid = rock().law.elastic.stress_increment(strain);
    const Eigen::Matrix3d w = bpcm::embed3<D>(0.5 * (a_mid - a_mid.transpose()));
    const Eigen::Matrix3d q =
        (Eigen::Matrix3d::Identity() - 0.5 * w).inverse() * (Eigen::Matrix3d::Identity() + 0.5 * w);
    Eigen::AngleAxisd turn(q);
    turn.angle() *= 0.5;
    const Eigen::Matrix3d h = turn.toRotationMatrix();
    Eigen::Matrix3d m;
    m << mid[0], mid[5], mid[4], mid[5], mid[1], mid[3], mid[4], mid[3], mid[2];
    const Eigen::Matrix3d r = h * m * h.transpose();
    bpcm::voigt out;
    out << r(0, 0), r(1, 1), r(2, 2), r(1, 2), r(0, 2), r(0, 1);
    return out;
  }();
  for (bpcm::index e = 0; e < sys.elements.size(); ++e) {
    const auto x = sys.coordinates(e);
    const auto g = E::shape_gradients(x);
    std::array<bpcm::vec<D>, E::nodes> v;
    for (int k = 0; k < E::nodes; ++k) v[k] = a * x[k] + b;
    const bpcm::voigt de =
        bpcm::strain_increment<D>(bpcm::midstep_velocity_gradient<E>(g, v, 1.0), 1.0);
    CHECK((de - strain).norm() <= 1e-12 * strain.norm());
    Eigen::Matrix<double, D * E::nodes, 1> u;
    for (int k = 0; k < E::nodes; ++k) u.template segment<D>(D * k) = v[k];
    CHECK((bpcm::b_matrix<E>(g) * u - strain_end).norm() <= 1e-12 * strain_end.norm());
    // f = −V Bᵀσ is the same as the ∇N form.
    const Eigen::Matrix<double, D * E::nodes, 1> f =
        -sys.elements.volume0[e] * bpcm::b_matrix<E>(g).transpose() * stress;
    const auto f_grad = bpcm::internal_forces<E>(g, sys.elements.volume0[e], stress);
    CHECK((f - f_grad.reshaped()).norm() <= 1e-12 * f.norm());
    CHECK((sys.elements.stress[e] - stress).norm() <= 1e-12 * stress.norm());
  }
  // Force scale: the force one element's stress puts on one of its nodes.
  const double scale = stress.norm() * std::pow(sys.elements.volume0[0], (D - 1.0) / D);
  bpcm::aabb<D> box;
  for (const auto& p : mesh.nodes) box.expand(p);
  int interior = 0;
  double boundary_force = 0.0;
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i) {
    const auto& p = sys.nodes.x0[i];
    const bool boundary =
        ((p - box.lo).array().abs() < 1e-12).any() || ((p - box.hi).array().abs() < 1e-12).any();
    if (boundary) {
      boundary_force = std::max(boundary_force, sys.nodes.f[i].norm());
      continue;
    }
    ++interior;
    CHECK(sys.nodes.f[i].norm() <= 1e-10 * scale);
  }
  CHECK(interior > 0);
  CHECK(boundary_force > 0.1 * scale);  // the boundary carries the traction: not a vacuous test
}

}  // namespace

TEST_CASE("tri3 shape gradients, area, mass and altitude") {
  const bpcm::tri3::coordinates x{bpcm::vec<2>(0, 0), bpcm::vec<2>(2, 0), bpcm::vec<2>(0, 1)};
  CHECK(bpcm::tri3::signed_measure(x) == bpcm::test::rel(1.0));
  const auto g = bpcm::tri3::shape_gradients(x);
  CHECK((g.rowwise().sum()).norm() < 1e-15);  // partition of unity
  // ∇N_i · x_j = δ_ij − 1/3 summed appropriately: check N reproduces x, i.e. Σ x_i ∇N_iᵀ = I.
  Eigen::Matrix2d id = Eigen::Matrix2d::Zero();
  for (int i = 0; i < 3; ++i) id += x[i] * g.col(i).transpose();
  CHECK((id - Eigen::Matrix2d::Identity()).norm() < 1e-14);
  // Smallest altitude: from the right angle onto the hypotenuse, 2A/L = 2/√5.
  CHECK(bpcm::smallest_altitude<bpcm::tri3>(g) == bpcm::test::rel(2.0 / std::sqrt(5.0)));
  CHECK(bpcm::lumped_node_mass<bpcm::tri3>(2500.0, 1.0) == bpcm::test::rel(2500.0 / 3));
  // CST internal force in closed form: f_ix = −(b_i σxx + c_i σxy)/2, f_iy = −(c_i σyy + b_i
  // σxy)/2.
  bpcm::voigt s;
  s << -3.0, 2.0, 0.5, 0, 0, 1.5;
  const auto f = bpcm::internal_forces<bpcm::tri3>(g, 1.0, s);
  for (int i = 0; i < 3; ++i) {
    const auto& pj = x[(i + 1) % 3];
    const auto& pk = x[(i + 2) % 3];
    const double bi = pj.y() - pk.y(), ci = pk.x() - pj.x();
    CHECK(f(0, i) == bpcm::test::rel(-0.5 * (bi * s[0] + ci * s[5])));
    CHECK(f(1, i) == bpcm::test::rel(-0.5 * (ci * s[1] + bi * s[5])));
  }
}

TEST_CASE("tet4 shape gradients, volume and altitude") {
  const bpcm::tet4::coordinates x{bpcm::vec<3>(0, 0, 0), bpcm::vec<3>(1, 0, 0),
                                  bpcm::vec<3>(0, 1, 0), bpcm::vec<3>(0, 0, 1)};
  CHECK(bpcm::tet4::signed_measure(x) == bpcm::test::rel(1.0 / 6.0));
  const auto g = bpcm::tet4::shape_gradients(x);
  CHECK((g.rowwise().sum()).norm() < 1e-15);
  Eigen::Matrix3d id = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 4; ++i) id += x[i] * g.col(i).transpose();
  CHECK((id - Eigen::Matrix3d::Identity()).norm() < 1e-14);
  // Altitude from the origin onto the face x + y + z = 1: 1/√3 = 3V/S.
  CHECK(bpcm::smallest_altitude<bpcm::tet4>(g) == bpcm::test::rel(1.0 / std::sqrt(3.0)));
  // FLAC3D form ∇N_i = −S_i n_i/(3V): for node 1, the face x = 0 has S n = (−1/2, 0, 0).
  CHECK(g(0, 1) == bpcm::test::rel(0.5 / (3.0 / 6.0)));
}

TEST_CASE("Jaumann rotation turns the stress with a rigid spin") {
  // Spin ω about z: L = [[0, −ω], [ω, 0]]. A uniaxial stress along x turns with the body.
  bpcm::voigt s;
  s << -1e6, 0, 0, 0, 0, 0;
  Eigen::Matrix2d l;
  const double w = 0.3;
  l << 0, -w, w, 0;
  const int steps = 1000;
  const double dt = (std::acos(-1.0) / 4) / w / steps;  // 45° in total
  for (int i = 0; i < steps; ++i) bpcm::jaumann_rotate<2>(s, l, dt);
  // The Hughes–Winget rotation turns by 2 atan(ωΔt/2) per step: 45° to within (ωΔt)²/12.
  CHECK(s[0] == bpcm::test::rel(-0.5e6).epsilon(1e-6));
  CHECK(s[1] == bpcm::test::rel(-0.5e6).epsilon(1e-6));
  CHECK(s[5] == bpcm::test::rel(-0.5e6).epsilon(1e-6));
  CHECK(s[2] == 0.0);
}

TEST_CASE("Jaumann rotation keeps the stress invariants at any spin, 2D and 3D") {
  // A general stress turned by large spin increments (0.5 rad per step) many times: an
  // orthogonal rotation keeps the trace and the norm; the first-order σ + (Wσ − σW)Δt grew the
  // norm by (ωΔt)² per step.
  bpcm::voigt s0;
  s0 << -3e6, 1e6, -2e6, 0.4e6, -0.7e6, 1.3e6;
  const auto norm2 = [](const bpcm::voigt& v) {
    return v.head<3>().squaredNorm() + 2.0 * v.tail<3>().squaredNorm();
  };
  bpcm::voigt s2 = s0, s3 = s0;
  s2[3] = s2[4] = 0.0;  // plane strain
  const bpcm::voigt s2_start = s2;
  Eigen::Matrix2d l2;
  l2 << 0.0, -5.0, 5.0, 0.0;
  Eigen::Matrix3d l3;
  l3 << 0.2, -5.0, 2.0, 5.0, -0.1, -3.0, -2.0, 3.0, 0.0;  // a spin with a little stretch
  for (int i = 0; i < 200; ++i) {
    bpcm::jaumann_rotate<2>(s2, l2, 0.1);
    bpcm::jaumann_rotate<3>(s3, l3, 0.1);
  }
  CHECK(s2.head<3>().sum() == bpcm::test::rel(s2_start.head<3>().sum()).epsilon(1e-12));
  CHECK(norm2(s2) == bpcm::test::rel(norm2(s2_start)).epsilon(1e-12));
  CHECK(s2[3] == 0.0);
  CHECK(s2[4] == 0.0);
  CHECK(s3.head<3>().sum() == bpcm::test::rel(s0.head<3>().sum()).epsilon(1e-12));
  CHECK(norm2(s3) == bpcm::test::rel(norm2(s0)).epsilon(1e-12));
}

TEST_CASE("patch test tri3 (irregular mesh)") {
  auto m = bpcm::structured_rectangle({0, 0}, {1, 2}, 5, 8);
  jitter_interior(m, 0.2, 7);
  patch_test<bpcm::tri3>(m);
}

TEST_CASE("patch test tet4 (irregular mesh)") {
  auto m = bpcm::structured_box({0, 0, 0}, {1, 1, 2}, 3, 3, 5);
  jitter_interior(m, 1.0 / 3, 11);
  patch_test<bpcm::tet4>(m);
}

TEST_CASE("lumped masses add up to the body mass") {
  bpcm::block_system<bpcm::tet4, bpcm::linear_elastic> sys;
  sys.add_body(bpcm::structured_box({0, 0, 0}, {0.1, 0.1, 0.2}, 2, 2, 4), rock());
  double total = 0.0;
  for (double m : sys.nodes.m) total += m;
  CHECK(total == bpcm::test::rel(2500.0 * 0.002).epsilon(1e-12));
  // Stable step 2/ω, ω² = 4 κ λ_max(G Gᵀ)/ρ with κ = 3K = 60 GPa (docs/theory.md §2.3). The
  // Kuhn tets of a cube of side a are congruent; for (0,0,0), (a,0,0), (a,a,0), (a,a,a) the
  // gradients are (−1,0,0)/a, (1,−1,0)/a, (0,1,−1)/a, (0,0,1)/a, so G Gᵀ = tridiag(−1, 2, −1)/a²
  // with λ_max = (2 + √2)/a².
  const double a = 0.05;
  const double omega_sq = 4.0 * 60e9 * (2.0 + std::sqrt(2.0)) / (a * a * 2500.0);
  CHECK(sys.critical_time_step() == bpcm::test::rel(2.0 / std::sqrt(omega_sq)).epsilon(1e-9));
}

TEST_CASE("inverted, degenerate and ill-connected elements are rejected") {
  bpcm::simplex_mesh<2> m;
  m.nodes = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {2, 0}};
  m.cells = {{0, 1, 2}, {0, 3, 2}};  // the second is clockwise
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> sys;
  std::string msg = message_of([&] { sys.add_body(m, rock()); });
  CHECK(has(msg, "bpcm: body 0: tri3 element 1 is inverted (signed area -0.5)"));
  m.cells = {{0, 1, 2}, {0, 1, 4}};  // collinear nodes
  msg = message_of([&] { sys.add_body(m, rock()); });
  CHECK(has(msg, "tri3 element 1 is degenerate (signed area 0)"));
  m.cells = {{0, 1, 7}};
  msg = message_of([&] { sys.add_body(m, rock()); });
  CHECK(has(msg, "tri3 element 0 refers to node 7 but the mesh has 5 nodes"));
  CHECK(sys.bodies.empty());  // nothing was added by the failed calls
  CHECK(sys.nodes.size() == 0);

  bpcm::simplex_mesh<3> t;
  t.nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  t.cells = {{0, 2, 1, 3}};
  bpcm::block_system<bpcm::tet4, bpcm::linear_elastic> sys3;
  msg = message_of([&] { sys3.add_body(t, rock()); });
  CHECK(has(msg, "tet4 element 0 is inverted (signed volume -0.16666666666666666)"));

  auto bad = rock();
  bad.density = -1;
  msg = message_of([&] { sys.add_body(bpcm::structured_rectangle({0, 0}, {1, 1}, 1, 1), bad); });
  CHECK(has(msg, "body 0: density must be > 0, got -1"));
}

TEST_CASE("an element turned inside out during a step is reported") {
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> sys;
  sys.add_body(bpcm::structured_rectangle({0, 0}, {1, 1}, 1, 1), rock());
  sys.nodes.x[2] = bpcm::vec<2>(-1, -1);  // push a corner through the opposite diagonal
  const std::string msg = message_of([&] { sys.step(1e-6); });
  CHECK(has(msg, "turned inside out during the step (signed area"));
}

TEST_CASE("several bodies keep their own nodes, elements and materials") {
  bpcm::block_system<bpcm::tri3, bpcm::linear_elastic> sys;
  auto heavy = rock();
  heavy.density = 10000.0;
  const auto b0 = sys.add_body(bpcm::structured_rectangle({0, 0}, {1, 1}, 2, 2), rock());
  const auto b1 = sys.add_body(bpcm::structured_rectangle({2, 0}, {3, 1}, 1, 1), heavy);
  CHECK(b0 == 0);
  CHECK(b1 == 1);
  CHECK(sys.nodes.size() == 9 + 4);
  CHECK(sys.elements.size() == 8 + 2);
  CHECK(sys.bodies[1].first_node == 9);
  CHECK(sys.bodies[1].first_element == 8);
  CHECK(sys.elements.body[9] == 1);
  CHECK(sys.material_of(9).density == 10000.0);
  for (auto id : sys.elements.nodes[9]) CHECK(id >= 9);  // connectivity offset into the store
  double m1 = 0.0;
  for (bpcm::index i = 9; i < 13; ++i) m1 += sys.nodes.m[i];
  CHECK(m1 == bpcm::test::rel(10000.0));
  // The stable step is the minimum over both bodies, each with its own density and size. A
  // right isosceles triangle of legs a has G Gᵀ = [[2, −1], [−1, 2]]/a², λ_max = 3/a², so with
  // κ = (M + 3K)/2 = 48 GPa its step is 2/√(3κ·3/(a²ρ)) = 2a/(3√(κ/ρ)).
  const auto step = [](double a, double rho) { return 2.0 * a / (3.0 * std::sqrt(48e9 / rho)); };
  CHECK(sys.critical_time_step() == bpcm::test::rel(std::min(step(0.5, 2500.0), step(1.0, 1e4))));
}
