#include <doctest/doctest.h>

#include "approx.hpp"
#include "model_config.hpp"

#include <algorithm>
#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/solve/model.hpp>
#include <map>
#include <numbers>
#include <random>
#include <type_traits>

using namespace bpcm;

namespace {
template <int Dim, class BlockLaw, class Generation>
using config = test::model_config<Dim, BlockLaw, Generation>;
using soft_2d = config<2, mohr_coulomb_softening, single_particle>;
using cluster_3d = config<3, mohr_coulomb_softening, random_cluster>;
using elastic_2d = config<2, linear_elastic, single_particle>;
using elastic_3d = config<3, linear_elastic, single_particle>;
using cluster_elastic_2d = config<2, linear_elastic, random_cluster>;
using cluster_elastic_3d = config<3, linear_elastic, random_cluster>;

template <int D>
block_material<mohr_coulomb_softening> rock() {
  return test::softening_rock(1e9, 1e6);
}

contact_material rock_contacts() {
  contact_material c;
  c.young = 1e9;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e6;
  c.cohesion = 1e6;
  return c;
}

template <class Model>
void spin_and_stretch(Model& m) {
  constexpr int D = Model::D;
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    vec<D> v = vec<D>::Zero();
    const vec<D>& x = m.blocks.nodes.x[i];
    v[0] = 0.3 - 0.7 * x[1] + 0.2 * x[0];
    v[1] = 0.1 + 0.9 * x[0] + 0.05 * x[1];
    m.blocks.nodes.v[i] = v;
  }
}
}  // namespace

TEST_CASE("single-particle replacement conserves mass and momentum and makes no kinetic energy") {
  model<soft_2d> m;
  const bpcm::index body =
      m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 4, 4), rock<2>(), 0);
  CHECK(body == 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
  spin_and_stretch(m);
  const double mass = m.total_mass();
  const vec<2> p = m.momentum();
  const double l = test::angular_momentum(m);
  const double kinetic = m.kinetic_energy();
  for (bpcm::index e : {5, 6, 17}) m.replace(e);
  CHECK(m.particles.size() == 3);
  CHECK(m.live_elements() == 29);
  CHECK(m.total_mass() == bpcm::test::rel(mass).epsilon(1e-14));
  CHECK((m.momentum() - p).norm() < 1e-13 * mass);
  // The particles spin with their elements; an inscribed disc has less inertia than its
  // element, so the spin angular momentum falls (keeping it spun them several times faster than
  // the elements and made energy), and the kinetic energy falls by at least the lumping term.
  double lumping = 0.0;
  for (const auto& r : m.replacements) lumping += r.kinetic_lumping;
  INFO("angular momentum ", l, " -> ", test::angular_momentum(m), ", kinetic ", kinetic, " -> ",
       m.kinetic_energy(), " J, lumping ", lumping, " J");
  CHECK(lumping < 0.0);
  CHECK(m.kinetic_energy() - kinetic <= lumping * (1 - 1e-12));
  // spin_and_stretch's rotation rate is ½(0.9 + 0.7) = 0.8 rad/s.
  for (bpcm::index i = 0; i < m.particles.size(); ++i)
    CHECK(m.particles.w[i] == bpcm::test::rel(0.8));
  CHECK(m.particle_origin[1] == 6);
  CHECK(m.replacements.size() == 3);
  CHECK_THROWS_WITH(m.replace(5), doctest::Contains("element 5 is not a live element"));
}

TEST_CASE("cluster replacement in 3D keeps mass and momentum; a node left alone leaves") {
  model<cluster_3d> m(42);
  m.add_block(structured_box(vec<3>(0, 0, 0), vec<3>(1, 1, 1), 1, 1, 1), rock<3>(), 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
  m.generation_params.count = 20;
  spin_and_stretch(m);
  const double mass = m.total_mass();
  const vec<3> p = m.momentum();
  for (bpcm::index e = 0; e < 6; ++e) m.replace(e);
  CHECK(m.particles.size() == 120);
  CHECK(m.live_elements() == 0);
  CHECK(m.total_mass() == bpcm::test::rel(mass).epsilon(1e-13));
  CHECK((m.momentum() - p).norm() < 1e-12 * mass);
  for (bpcm::index n = 0; n < m.blocks.nodes.size(); ++n) {
    CHECK(m.blocks.nodes.m[n] == 0.0);
    CHECK(m.blocks.nodes.fully_fixed(n));
  }
}

TEST_CASE("a block slides down a fixed incline by semi-spring contact: s = a t²/2") {
  // 2D: a bed (fixed) and a small block resting on it, both rotated by the slope angle.
  const double theta = 30.0 * std::numbers::pi / 180.0, phi = 20.0;
  const double g = 9.81;
  model<elastic_2d> m;
  linear_elastic::params ep{elastic_moduli::from_young_poisson(1e8, 0.25)};
  auto bed = structured_rectangle(vec<2>(-2, -0.5), vec<2>(6, 0), 16, 1);
  auto top = structured_rectangle(vec<2>(0, 0), vec<2>(0.5, 0.5), 2, 2);
  const Eigen::Rotation2Dd rot(-theta);  // the slope goes down towards +x
  for (auto& x : bed.nodes) x = rot * x;
  for (auto& x : top.nodes) x = rot * x;
  const bpcm::index bed_body = m.add_block(bed, block_material<linear_elastic>{2500.0, ep}, 0);
  m.add_block(top, block_material<linear_elastic>{2500.0, ep}, 1);
  m.fix_body(bed_body);
  contact_material interface;
  interface.young = 1e8;
  interface.poisson = 0.25;
  interface.friction_deg = phi;
  m.set_contact(0, 1, brittle_mohr_coulomb::from(interface));
  m.set_contact(0, 0, brittle_mohr_coulomb::from(interface));
  m.set_contact(1, 1, brittle_mohr_coulomb::from(interface));
  m.set_gravity(vec<2>(0, -g));
  m.use_stable_time_step();
  m.settle(0.05);
  const vec<2> start = m.blocks.nodes.x[m.blocks.bodies[1].first_node];
  const double t_end = 0.5;
  m.run_until(t_end);
  const vec<2> moved = m.blocks.nodes.x[m.blocks.bodies[1].first_node] - start;
  const vec<2> down(std::cos(theta), -std::sin(theta));
  const double s = moved.dot(down);
  const double a = g * (std::sin(theta) - std::cos(theta) * std::tan(phi * std::numbers::pi / 180));
  const double s_exact = 0.5 * a * m.time * m.time;
  INFO("s = ", s, " exact ", s_exact);
  CHECK(m.block_contacts().size() > 0);
  CHECK(std::abs(s / s_exact - 1.0) < 0.01);
}

namespace {
template <int D>
block_material<linear_elastic> elastic_rock() {
  return {2500.0, linear_elastic::params(elastic_moduli::from_young_poisson(1e9, 0.25))};
}
}  // namespace

// Eq. 30 in discrete form: the contacts a cluster forms across each side of its element carry,
// together, the force σ n |side| the element carried there, and contacts inside the cluster
// start stress-free, so the replacement kicks neither the neighbours nor the cluster.
namespace side_by_side {
/// A uniform anisotropic stress in every element of m.
template <int D>
voigt uniform_stress() {
  voigt sigma;
  sigma << -2e6, -1e6, -1.5e6, 0.3e6, -0.4e6, 0.5e6;  // xx yy zz yz xz xy
  if constexpr (D == 2) sigma[3] = sigma[4] = 0.0;
  return sigma;
}

template <class Model>
element_snapshot<Model::D> snapshot(const Model& m, bpcm::index e) {
  element_snapshot<Model::D> s;
  for (int j = 0; j <= Model::D; ++j) {
    s.x[j] = m.blocks.nodes.x[m.blocks.elements.nodes[e][j]];
    s.v[j].setZero();
  }
  return s;
}

/// Elements with a neighbour across every side.
template <int D>
std::vector<bpcm::index> interior_elements(const simplex_mesh<D>& mesh) {
  std::map<std::array<bpcm::index, D>, int> count;
  auto side = [&](bpcm::index e, int k) {
    std::array<bpcm::index, D> nodes;
    for (int j = 0, c = 0; j <= D; ++j)
      if (j != k) nodes[c++] = mesh.cells[e][j];
    std::sort(nodes.begin(), nodes.end());
    return nodes;
  };
  const auto ne = static_cast<bpcm::index>(mesh.cells.size());
  for (bpcm::index e = 0; e < ne; ++e)
    for (int k = 0; k <= D; ++k) ++count[side(e, k)];
  std::vector<bpcm::index> out;
  for (bpcm::index e = 0; e < ne; ++e) {
    bool all = true;
    for (int k = 0; k <= D; ++k) all = all && count[side(e, k)] == 2;
    if (all) out.push_back(e);
  }
  return out;
}

/// What replacing element e of m (uniform stress sigma) passed on, side by side.
template <int D>
struct passed {
  std::array<vec<D>, D + 1> force;     ///< on the element's particles, per side
  std::array<vec<D>, D + 1> expected;  ///< σ n |side|
  std::array<int, D + 1> contacts{};
  vec<D> net = vec<D>::Zero();
  int internal = 0;
  int vertex = 0;       ///< crossing contacts on a block vertex
  double fraction = 0;  ///< of σ n |side| on side 0
  double scale = 0;     ///< |σ| |side| for the tolerances
};

template <class Model>
passed<Model::D> replace_and_sum(Model& m, bpcm::index e, const voigt& sigma) {
  constexpr int D = Model::D;
  const element_snapshot<D> snap = snapshot(m, e);
  m.replace(e);
  m.stable_time_step();  // detects the new contacts and loads them
  passed<D> out;
  for (auto& f : out.force) f.setZero();
  const auto& contacts = m.contacts();
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const auto& c = contacts[i];
    const auto& s = m.history().state(static_cast<bpcm::index>(i));
    const bool pair = c.key.kind == contact_kind::particle_particle;
    const bool a_in = m.particle_origin[c.key.a] == e;
    const bool b_in = pair && m.particle_origin[c.key.b] == e;
    if (a_in && b_in) {
      ++out.internal;
      CHECK(s.fn == 0.0);
      CHECK(s.fs.norm() == 0.0);
      CHECK(s.tensile > 0.0);  // bonded with the block's strength
      continue;
    }
    if (!a_in && !b_in) continue;
    // Force on the element's particle: on body 2 it is fn n + fs.
    const vec<D> on_body_2 = s.fn * c.normal + s.fs;
    const vec<D> f = pair && a_in ? vec<D>(-on_body_2) : on_body_2;
    // The side: for a contact with a block, the side its cell lies across (the cell has all of
    // the side's nodes); for one with a particle, the side whose plane the contact point lies
    // beyond the most, a vertex shared by two sides going to the one the contact normal (out
    // of the element) points along.
    const vec<D> out_normal = pair && a_in ? vec<D>(c.normal) : vec<D>(-c.normal);
    int side = -1;
    if (!pair) {
      const auto& cell = m.blocks.elements.nodes[c.key.b];
      const auto& own = m.blocks.elements.nodes[e];
      for (int k = 0; k <= D && side < 0; ++k) {
        bool across = true;
        for (int j = 0; j <= D; ++j)
          if (j != k) across = across && std::find(cell.begin(), cell.end(), own[j]) != cell.end();
        if (across) side = k;
      }
      REQUIRE(side >= 0);
    } else {
      double best = -1e9;
      for (int k = 0; k <= D; ++k) {
        const auto [n, offset] = snap.facet_plane(k);
        const double score = n.dot(c.point) - offset + 1e-9 * n.dot(out_normal);
        if (score > best) best = score, side = k;
      }
    }
    if (!pair && c.node_count == 1) ++out.vertex;
    out.force[side] += f;
    ++out.contacts[side];
    out.net += f;
  }
  for (int k = 0; k <= D; ++k)
    out.expected[k] = snap.facet_measure(k) * traction<D>(sigma, snap.facet_plane(k).first);
  out.fraction = out.force[0].dot(out.expected[0]) / out.expected[0].squaredNorm();
  out.scale = sigma.cwiseAbs().maxCoeff() * snap.facet_measure(0);
  return out;
}

/// Every side passes the same fraction f of σ n |side|: f = 1 unless the contact springs would
/// then store more than the element's strain energy, and then they store exactly that.
template <class Model, int D>
void check_every_side(const Model& m, const passed<D>& p) {
  const replacement_record& rec = m.replacements.back();
  CHECK(p.fraction > 0.0);
  CHECK(p.fraction <= 1.0 + 1e-12);
  if (p.fraction < 1.0 - 1e-12)
    CHECK(rec.preload_energy == doctest::Approx(rec.strain_energy).epsilon(1e-12));
  CHECK(rec.preload_energy <= rec.strain_energy * (1 + 1e-12));
  for (int k = 0; k <= D; ++k) {
    CHECK(p.contacts[k] > 0);
    CHECK((p.force[k] - p.fraction * p.expected[k]).norm() < 1e-12 * p.scale);
  }
  CHECK(p.net.norm() < 1e-12 * p.scale);
}

/// A unit square (cube) mesh whose inner nodes are moved by up to `jitter` of the spacing, so
/// that no two elements are alike.
template <int D>
simplex_mesh<D> jittered_mesh(int n, double jitter) {
  simplex_mesh<D> mesh;
  if constexpr (D == 2)
    mesh = structured_rectangle(vec<2>::Zero(), vec<2>::Ones(), n, n);
  else
    mesh = structured_box(vec<3>::Zero(), vec<3>::Ones(), n, n, n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-jitter / n, jitter / n);
  for (auto& x : mesh.nodes)
    if ((x.array() > 1e-9).all() && (x.array() < 1 - 1e-9).all())
      for (int k = 0; k < D; ++k) x[k] += u(rng);
  return mesh;
}
}  // namespace side_by_side

namespace side_by_side {
/// A cluster of up to 40 particles (fewer with the radius bound `ratio`) replaces the element
/// of a stressed 3 × 3 (× 3) block nearest its centre, which has a neighbour across every side;
/// returns the number of particles made.
template <class T>
std::size_t cluster_on_the_centre_element(double ratio) {
  constexpr int D = T::dim;
  model<T> m(1);
  const vec<D> lo = vec<D>::Zero(), hi = vec<D>::Ones();
  if constexpr (D == 2)
    m.add_block(structured_rectangle(lo, hi, 3, 3), elastic_rock<D>(), 0);
  else
    m.add_block(structured_box(lo, hi, 3, 3, 3), elastic_rock<D>(), 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
  m.generation_params.count = 40;
  m.generation_params.min_radius_ratio = ratio;
  const voigt sigma = uniform_stress<D>();
  for (bpcm::index e = 0; e < m.blocks.elements.size(); ++e) m.blocks.elements.stress[e] = sigma;
  bpcm::index e = 0;
  double nearest = 1e9;
  for (bpcm::index k = 0; k < m.blocks.elements.size(); ++k) {
    const double d = (snapshot(m, k).centroid() - 0.5 * hi).norm();
    if (d < nearest) nearest = d, e = k;
  }
  const auto before = static_cast<std::size_t>(m.particles.size());
  const auto p = replace_and_sum(m, e, sigma);
  const std::size_t made = static_cast<std::size_t>(m.particles.size()) - before;
  const replacement_record& rec = m.replacements.back();
  MESSAGE(D, "D, radius bound ", ratio, ", ", made, " particles: sides pass ", p.fraction,
          " of σ n |side|; preload ", rec.preload_energy, " J, the element's strain energy ",
          rec.strain_energy, " J; ", p.vertex, " contacts on block vertices");
  CHECK(p.internal > 0);
  check_every_side(m, p);
  return made;
}
}  // namespace side_by_side

TEST_CASE_TEMPLATE("Eq. 30: a cluster takes over its element's stress side by side", T,
                   cluster_elastic_2d, cluster_elastic_3d) {
  CHECK(side_by_side::cluster_on_the_centre_element<T>(0.0) == 40);
}

TEST_CASE_TEMPLATE("Eq. 30: a cluster of fewer, larger particles (radius bound) does the same", T,
                   cluster_elastic_2d, cluster_elastic_3d) {
  // With a bound of 0.3 of the inscribed radius the 40-particle range (from 0.13 (tri3) and
  // 0.27 (tet4) of it) leaves 7 and 29 particles; their contacts still pass σ n |side|.
  const std::size_t made = side_by_side::cluster_on_the_centre_element<T>(0.3);
  CHECK(made < 40);
  CHECK(made > 1);
}

TEST_CASE_TEMPLATE(
    "Eq. 30: the single inscribed particle passes its element's stress across "
    "every side",
    T, elastic_2d, elastic_3d) {
  // The particle sits at the centroid with the radius of the nearest side, so it touches that
  // side only; the others are reached across its gap to them (within the Eq. 2 bound). Every
  // interior element of a jittered mesh, one model each.
  constexpr int D = T::dim;
  const auto mesh = side_by_side::jittered_mesh<D>(D == 2 ? 4 : 3, 0.2);
  const voigt sigma = side_by_side::uniform_stress<D>();
  int tried = 0;
  for (const bpcm::index e : side_by_side::interior_elements(mesh)) {
    model<T> m(1);
    m.add_block(mesh, elastic_rock<D>(), 0);
    m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
    for (bpcm::index k = 0; k < m.blocks.elements.size(); ++k) m.blocks.elements.stress[k] = sigma;
    CAPTURE(e);
    const auto p = side_by_side::replace_and_sum(m, e, sigma);
    CHECK(p.internal == 0);
    side_by_side::check_every_side(m, p);
    ++tried;
  }
  MESSAGE(D, "D: ", tried, " interior elements, each passing σ n |side| across every side");
  CHECK(tried >= (D == 2 ? 16 : 60));
}

TEST_CASE("Eq. 30: a side whose nearest point is a vertex of a nearer side is reached there") {
  // The centroid of this triangle projects beyond side BC, so the point of BC nearest to its
  // inscribed particle is vertex B (gap 0.20 m, below the particle's diameter 0.28 m), which
  // is also an end of side AB, 0.075 m away. The narrow phase keeps one contact per shared
  // feature, on the closer facet (detect/particle_block.hpp, rule 4c), except for the sides of
  // a replaced element at the detection after it: BC is reached at its vertex B, through its own
  // cell, and passes f σ n |BC| like the other two sides.
  simplex_mesh<2> mesh;
  mesh.nodes = {{-1.2, 1.0}, {0, 0}, {1, 0}, {0.5, -0.8}, {0.5, 1.2}, {-1.2, -0.3}};
  mesh.cells = {{0, 1, 2}, {1, 3, 2}, {2, 4, 0}, {0, 5, 1}};
  model<elastic_2d> m(1);
  m.add_block(mesh, elastic_rock<2>(), 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
  const voigt sigma = side_by_side::uniform_stress<2>();
  for (bpcm::index k = 0; k < 4; ++k) m.blocks.elements.stress[k] = sigma;
  const auto p = side_by_side::replace_and_sum(m, 0, sigma);
  CHECK(p.contacts[0] == 1);  // side BC, opposite node A: one contact, on vertex B
  CHECK(p.vertex == 1);
  side_by_side::check_every_side(m, p);
}

TEST_CASE("Eq. 2: a contact tolerance reaching across a particle or an element is a bpcm error") {
  // The 2 × 2 right triangles of the unit square have the smallest altitude 0.5/√2 = 0.354 m.
  auto make = [](double radius, double tol) {
    model<soft_2d> m(1);
    m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 2, 2), rock<2>(), 0);
    m.add_particle(vec<2>(0.5, 2.0), radius, 2500, 0);
    m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
    m.settings.contact_tolerance = tol;
    return m;
  };
  CHECK_NOTHROW(make(0.1, 0.15).step());
  CHECK_THROWS_WITH(make(0.1, 0.25).step(),
                    doctest::Contains("contact_tolerance 0.25 m is not below the diameter 0.2 m "
                                      "of particle 0"));
  CHECK_THROWS_WITH(make(0.3, 0.4).step(),
                    doctest::Contains("is not below the smallest altitude 0.3535533905"));
  CHECK_THROWS_WITH(make(0.1, -1e-3).step(), doctest::Contains("must be >= 0"));
}
