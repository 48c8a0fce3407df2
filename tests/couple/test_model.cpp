#include <doctest/doctest.h>

#include "approx.hpp"
#include "model_config.hpp"

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/solve/model.hpp>
#include <numbers>
#include <type_traits>

using namespace bpcm;

namespace {
template <int Dim, class BlockLaw, class Generation>
using config = test::model_config<Dim, BlockLaw, Generation>;
using soft_2d = config<2, mohr_coulomb_softening, single_particle>;
using cluster_3d = config<3, mohr_coulomb_softening, random_cluster>;
using elastic_2d = config<2, linear_elastic, single_particle>;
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
TEST_CASE_TEMPLATE("Eq. 30: a cluster takes over its element's stress side by side", T,
                   cluster_elastic_2d, cluster_elastic_3d) {
  constexpr int D = T::dim;
  model<T> m(1);
  const vec<D> lo = vec<D>::Zero(), hi = vec<D>::Ones();
  if constexpr (D == 2)
    m.add_block(structured_rectangle(lo, hi, 3, 3), elastic_rock<D>(), 0);
  else
    m.add_block(structured_box(lo, hi, 3, 3, 3), elastic_rock<D>(), 0);
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock_contacts()));
  m.generation_params.count = 40;
  voigt sigma;
  sigma << -2e6, -1e6, -1.5e6, 0.3e6, -0.4e6, 0.5e6;  // xx yy zz yz xz xy
  if constexpr (D == 2) sigma[3] = sigma[4] = 0.0;
  for (bpcm::index e = 0; e < m.blocks.elements.size(); ++e) m.blocks.elements.stress[e] = sigma;
  // The element whose centroid is nearest the centre has a neighbour across every side. (The
  // seed gives a cluster that reaches all of them: a side no particle reaches passes no preload,
  // see docs/coupling.md.)
  bpcm::index e = 0;
  double nearest = 1e9;
  element_snapshot<D> snap;
  for (bpcm::index k = 0; k < m.blocks.elements.size(); ++k) {
    element_snapshot<D> s;
    for (int j = 0; j <= D; ++j) {
      s.x[j] = m.blocks.nodes.x[m.blocks.elements.nodes[k][j]];
      s.v[j].setZero();
    }
    const double d = (s.centroid() - 0.5 * hi).norm();
    if (d < nearest) nearest = d, e = k, snap = s;
  }
  m.replace(e);
  m.stable_time_step();  // detects the new contacts and loads them
  std::array<vec<D>, D + 1> side_force;
  std::array<int, D + 1> side_contacts{};
  for (auto& f : side_force) f.setZero();
  vec<D> net = vec<D>::Zero();
  int internal = 0;
  const auto& contacts = m.contacts();
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const auto& c = contacts[i];
    const auto& s = m.history().state(static_cast<bpcm::index>(i));
    const bool pair = c.key.kind == contact_kind::particle_particle;
    const bool a_in = m.particle_origin[c.key.a] == e;
    const bool b_in = pair && m.particle_origin[c.key.b] == e;
    if (a_in && b_in) {
      ++internal;
      CHECK(s.fn == 0.0);
      CHECK(s.fs.norm() == 0.0);
      CHECK(s.tensile > 0.0);  // bonded with the block's strength
      continue;
    }
    if (!a_in && !b_in) continue;
    // Force on the cluster's particle: on body 2 it is fn n + fs.
    const vec<D> on_body_2 = s.fn * c.normal + s.fs;
    const vec<D> f = pair && a_in ? vec<D>(-on_body_2) : on_body_2;
    int side = 0;
    double excess = -1e9;
    for (int k = 0; k <= D; ++k) {
      const auto [n, offset] = snap.facet_plane(k);
      if (n.dot(c.point) - offset > excess) excess = n.dot(c.point) - offset, side = k;
    }
    side_force[side] += f;
    ++side_contacts[side];
    net += f;
  }
  CHECK(internal > 0);
  const double scale = sigma.cwiseAbs().maxCoeff() * snap.facet_measure(0);
  // Every side passes the same fraction f of σ n |side|: f = 1 unless the contact springs would
  // then store more than the element's strain energy, and then they store exactly that.
  const vec<D> first = snap.facet_measure(0) * traction<D>(sigma, snap.facet_plane(0).first);
  const double f = side_force[0].dot(first) / first.squaredNorm();
  const replacement_record& rec = m.replacements.back();
  MESSAGE(D, "D: sides pass ", f, " of σ n |side|; preload ", rec.preload_energy,
          " J, the element's strain energy ", rec.strain_energy, " J");
  CHECK(f > 0.0);
  CHECK(f <= 1.0 + 1e-12);
  if (f < 1.0 - 1e-12)
    CHECK(rec.preload_energy == doctest::Approx(rec.strain_energy).epsilon(1e-12));
  CHECK(rec.preload_energy <= rec.strain_energy * (1 + 1e-12));
  for (int k = 0; k <= D; ++k) {
    REQUIRE(side_contacts[k] > 0);
    const auto [n, offset] = snap.facet_plane(k);
    const vec<D> expected = snap.facet_measure(k) * traction<D>(sigma, n);
    CHECK((side_force[k] - f * expected).norm() < 1e-12 * scale);
  }
  CHECK(net.norm() < 1e-12 * scale);
}

TEST_CASE("the bonds of a failed element's particles: the contact table's or its own strength") {
  // An element that failed in tension (T = 0) with half its cohesion left is replaced by a
  // cluster. By default (the paper's reading) its particles' first contacts take the contact
  // table's T0 and C0; with inherited_strength::failed_element they take the element's own
  // strength, so they carry no tension from the start.
  using cluster_soft_2d = config<2, mohr_coulomb_softening, random_cluster>;
  for (const auto policy :
       {inherited_strength::contact_table, inherited_strength::failed_element}) {
    model<cluster_soft_2d> m(3);
    m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 3, 3), rock<2>(), 0);
    contact_material table = rock_contacts();
    table.tensile = 2e6;  // the table's strength differs from the rock's 1 MPa
    table.cohesion = 3e6;
    m.set_contact(0, 0, brittle_mohr_coulomb::from(table));
    m.generation_params.count = 12;
    m.settings.bond_strength = policy;
    const bpcm::index e = 8;  // inside the mesh
    m.blocks.elements.state[e].t = 0.0;
    m.blocks.elements.state[e].c = 0.5e6;
    m.replace(e);
    m.stable_time_step();  // detects the first contacts and bonds them
    int bonds = 0;
    const auto& contacts = m.contacts();
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const auto& c = contacts[i];
      const bool pair = c.key.kind == contact_kind::particle_particle;
      if (m.particle_origin[c.key.a] != e && !(pair && m.particle_origin[c.key.b] == e)) continue;
      const auto& s = m.history().state(static_cast<bpcm::index>(i));
      ++bonds;
      if (policy == inherited_strength::contact_table) {
        CHECK(s.tensile == 2e6);
        CHECK(s.cohesion == 3e6);
      } else {
        CHECK(s.tensile == 0.0);
        CHECK(s.cohesion == 0.5e6);
        CHECK(brittle_mohr_coulomb::intact<2>(s));  // sheared, still cohesive
      }
    }
    CHECK(bonds > 12);
  }
}
