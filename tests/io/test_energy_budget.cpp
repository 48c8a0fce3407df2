#include <doctest/doctest.h>

#include "model_config.hpp"

#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/energy_budget.hpp>
#include <bpcm/solve/model.hpp>
#include <fstream>
#include <numbers>
#include <string>

using namespace bpcm;

namespace {
template <int D>
using elastic_config = test::model_config<D, linear_elastic>;
}  // namespace

TEST_CASE_TEMPLATE("a free elastic block vibrating and spinning: the budget closes to 0.1 %", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  model<elastic_config<D>> m;
  const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e7, 0.3)};
  if constexpr (D == 2) {
    m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 0.5), 6, 3), {2000.0, ep}, 0);
  } else {
    m.add_block(structured_box(vec<3>(0, 0, 0), vec<3>(1, 0.5, 0.5), 3, 2, 2), {2000.0, ep}, 0);
  }
  // A stretching and spinning velocity field: the block vibrates while it rotates and drifts.
  for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
    const vec<D>& x = m.blocks.nodes.x[i];
    vec<D> v = vec<D>::Zero();
    v[0] = 0.2 * (x[0] - 0.5) - 0.3 * x[1];
    v[1] = 0.3 * (x[0] - 0.5) + 0.2;
    m.blocks.nodes.v[i] = v;
  }
  m.use_stable_time_step();
  energy_budget<D> budget(50);
  double worst = 0.0, peak_strain = 0.0;
  auto track = [&](const auto&) {
    worst = std::max(worst, std::abs(budget.current().residual));
    peak_strain = std::max(peak_strain, budget.current().strain);
  };
  m.run_until(0.4, budget, track);
  const double scale = budget.scale();
  INFO("steps ", m.step_count, ", worst residual ", worst, " J of scale ", scale,
       " J, peak strain energy ", peak_strain, " J, block dissipation ",
       budget.current().block_dissipation, " J");
  CHECK(m.step_count > 300);
  CHECK(peak_strain > 0.05 * scale);  // energy really moves between kinetic and strain
  CHECK(worst < 1e-3 * scale);
  CHECK(std::abs(budget.current().block_dissipation) < 1e-3 * scale);
  CHECK(std::abs(budget.current().work_contacts) < 1e-12 * scale);  // no contact
  CHECK(budget.rows.size() > 5);
}

TEST_CASE(
    "a block sliding down a rough incline: the budget closes to 1 % and friction takes "
    "mu N s") {
  // The incline of tests/couple/test_model.cpp: a fixed bed and a block on it, rotated by θ.
  const double theta = 30.0 * std::numbers::pi / 180.0, phi = 20.0, g = 9.81;
  model<elastic_config<2>> m;
  const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e8, 0.25)};
  auto bed = structured_rectangle(vec<2>(-2, -0.5), vec<2>(6, 0), 16, 1);
  auto top = structured_rectangle(vec<2>(0, 0), vec<2>(0.5, 0.5), 2, 2);
  const Eigen::Rotation2Dd rot(-theta);
  for (auto& x : bed.nodes) x = rot * x;
  for (auto& x : top.nodes) x = rot * x;
  m.fix_body(m.add_block(bed, {2500.0, ep}, 0));
  const bpcm::index block = m.add_block(top, {2500.0, ep}, 1);
  contact_material interface;
  interface.young = 1e8;
  interface.poisson = 0.25;
  interface.friction_deg = phi;
  for (auto [a, b] : {std::pair{0, 1}, std::pair{0, 0}, std::pair{1, 1}})
    m.set_contact(a, b, brittle_mohr_coulomb::from(interface));
  m.set_gravity(vec<2>(0, -g));
  m.use_stable_time_step();
  m.settle(0.05);
  const bpcm::index corner = m.blocks.bodies[block].first_node;
  const vec<2> start = m.blocks.nodes.x[corner];
  energy_budget<2> budget(20);
  m.run_until(0.5, budget);
  // The budget as CSV, for docs/reliability.md (scripts/plot_energy_budget.py draws it).
  {
    std::ofstream csv(std::string(BPCM_TEST_BINARY_DIR) + "/energy_budget_slide.csv");
    csv.precision(10);
    energy_row::header(csv);
    for (const energy_row& row : budget.rows) row.write(csv);
    budget.current().write(csv);
  }
  const vec<2> down(std::cos(theta), -std::sin(theta));
  const double s = (m.blocks.nodes.x[corner] - start).dot(down);
  const double mass = 2500.0 * 0.25;
  const double friction = std::tan(phi * std::numbers::pi / 180.0) * mass * g * std::cos(theta) * s;
  const energy_row& r = budget.current();
  INFO("slid ", s, " m; friction mu N s = ", friction, " J, taken by contacts ", -r.work_contacts,
       " J; residual ", r.residual, " J of scale ", budget.scale(), " J; potential drop ",
       budget.initial().potential - r.potential, " J, kinetic ", r.kinetic_translation, " J");
  CHECK(s > 0.1);
  CHECK(std::abs(r.residual) < 0.01 * budget.scale());
  CHECK(std::abs(-r.work_contacts / friction - 1.0) < 0.01);
  CHECK(r.work_supports == doctest::Approx(0.0));  // the bed is held at rest: no work
}

TEST_CASE_TEMPLATE(
    "a free elastic block spinning at 20 to 60 rad/s keeps its energy to 1e-3 over 1 s", T,
    std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // A rigid rotation strains nothing: the velocity gradient of the step is taken on the midpoint
  // configuration (midstep_velocity_gradient), where it is skew for a rotation, and the stress is
  // turned by an orthogonal rotation (jaumann_rotated). With the gradient on the end-of-step
  // configuration and the first-order stress rotation the tri3 block gained 35 % of its energy at
  // 40 rad/s and the tet4 block 27 % (docs/theory.md §2.1).
  constexpr int D = T::value;
  for (double omega : {20.0, 40.0, 60.0}) {
    CAPTURE(omega);
    model<elastic_config<D>> m;
    m.settings.replacement = false;
    const linear_elastic::params ep{elastic_moduli::from_young_poisson(1e9, 0.25)};
    if constexpr (D == 2) {
      m.add_block(structured_rectangle(vec<2>(-0.2, -0.1), vec<2>(0.2, 0.1), 2, 1), {2500.0, ep},
                  0);
    } else {
      m.add_block(structured_box(vec<3>(-0.2, -0.1, -0.1), vec<3>(0.2, 0.1, 0.1), 2, 1, 1),
                  {2500.0, ep}, 0);
    }
    // spin about z (and in 3D a tumble about x too), about the centroid at the origin
    vec<3> w(0.0, 0.0, omega);
    if constexpr (D == 3) w.x() = 0.5 * omega;
    for (bpcm::index i = 0; i < m.blocks.nodes.size(); ++i) {
      vec<3> x = vec<3>::Zero();
      x.template head<D>() = m.blocks.nodes.x[i];
      m.blocks.nodes.v[i] = w.cross(x).template head<D>();
    }
    m.use_stable_time_step();
    energy_budget<D> budget(0);
    m.run_until(1.0, budget);
    const energy_row& r = budget.current();
    const double e0 = budget.initial().mechanical(), e1 = r.mechanical();
    MESSAGE(D, "D at ", omega, " rad/s: ", m.step_count, " steps, energy ", e0, " J -> ", e1,
            " J (kinetic ", r.kinetic_translation, " J, strain ", r.strain, " J)");
    CHECK(std::abs(e1 - e0) < 1e-3 * e0);
    CHECK(r.kinetic_translation > 0.99 * e0);  // it still spins: the rotation is not lost
  }
}

TEST_CASE("a frictionless elastic particle impact gives back what the contact took") {
  model<elastic_config<2>> m;
  contact_material c;
  c.young = 1e7;
  c.poisson = 0.25;
  c.friction_deg = 0;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  m.add_particle(vec<2>(0, 0), 0.1, 2000.0, 0);
  m.add_particle(vec<2>(0.25, 0.02), 0.1, 2000.0, 0);
  m.particles.v[1] = vec<2>(-1.0, 0.0);
  m.particles.prescribe(0, vec<2>::Zero());
  m.use_stable_time_step();
  energy_budget<2> budget(0);
  double took = 0.0;
  auto track = [&](const auto&) { took = std::max(took, -budget.current().work_contacts); };
  m.run_until(0.2, budget, track);
  const energy_row& r = budget.current();
  INFO("kinetic before ", budget.initial().kinetic_translation, " J, after ",
       r.kinetic_translation + r.kinetic_rotation, " J, contacts took at most ", took,
       " J and keep ", -r.work_contacts, " J");
  CHECK(m.contacts().empty());  // the particles have separated
  CHECK(took > 0.3 * budget.initial().kinetic_translation);
  // Leap-frog's discrete impact (partial first and last steps) loses a fraction of a percent.
  CHECK(std::abs(r.work_contacts) < 5e-3 * budget.initial().kinetic_translation);
  CHECK(r.kinetic_translation + r.kinetic_rotation ==
        doctest::Approx(budget.initial().kinetic_translation + r.work_contacts).epsilon(1e-9));
  CHECK(std::abs(r.residual) < 1e-3 * budget.scale());
}

TEST_CASE("a disc rolling to rest on a block: the budget books what the rolling couple took") {
  // A constant rolling couple μ_r R m g stops a disc rolling at v0 on a flat bed (docs/theory.md
  // §3.6): all of its kinetic energy ½ m v0² (1 + k) goes into the contact, the potential stays.
  model<elastic_config<2>> m;
  m.settings.replacement = false;
  const block_material<linear_elastic> bed{
      2500.0, linear_elastic::params{elastic_moduli::from_young_poisson(1e9, 0.25)}};
  m.fix_body(m.add_block(structured_rectangle({-1.0, -0.2}, {1.0, 0.0}, 2, 1), bed, 1));
  contact_material grain;
  grain.young = 1e7;
  grain.friction_deg = 30.0;
  grain.rolling_friction = 0.2;
  m.set_contact(0, 1, brittle_mohr_coulomb::particle_block(grain, grain));
  const double r = 0.05, v0 = 0.5, g = 9.81;
  const bpcm::index p = m.add_particle(vec<2>(-0.6, r), r, 2500.0, 0);
  const double kn = grain.young * 2.0;                // Eq. 27: E A_c/R, A_c = 2R
  m.particles.x[p].y() -= m.particles.m[p] * g / kn;  // resting at its static overlap
  m.particles.v[p].x() = v0;
  m.particles.w[p] = -v0 / r;
  m.set_gravity(vec<2>(0.0, -g));
  m.set_time_step(std::numbers::pi * std::sqrt(m.particles.m[p] / kn) / 50.0);
  energy_budget<2> budget(0);
  m.run_until(0.6, budget);
  const energy_row& r0 = budget.current();
  const double k0 = budget.initial().kinetic_translation + budget.initial().kinetic_rotation;
  INFO("kinetic before ", k0, " J, after ", r0.kinetic_translation + r0.kinetic_rotation,
       " J; contacts took ", -r0.work_contacts, " J; residual ", r0.residual, " J");
  CHECK(std::abs(m.particles.v[p].x()) < 1e-2 * v0);  // at rest after v0 (1 + k)/(μ_r g) = 0.38 s
  CHECK(k0 == doctest::Approx(0.5 * m.particles.m[p] * v0 * v0 * 1.5).epsilon(1e-9));
  CHECK(-r0.work_contacts == doctest::Approx(k0).epsilon(1e-2));
  CHECK(std::abs(r0.residual) < 1e-6 * budget.scale());
}

TEST_CASE("a bonded bar pulled apart breaks: the budget closes and the break dissipates") {
  // Ten bonded discs in a row, the left half moving left and the right half right: the bonds
  // stretch, the weakest place breaks (Eq. 19) and the halves fly apart, vibrating. Breaking a
  // bond drops its spring energy: the contacts take it (−W_contacts > 0 at the end, the kinetic
  // energy is below its start) while the balance still closes.
  model<elastic_config<2>> m;
  contact_material rock;
  rock.young = 1e8;
  rock.poisson = 0.25;
  rock.friction_deg = 30;
  rock.tensile = 1e5;
  rock.cohesion = 1e5;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(rock));
  const int n = 10;
  const double r = 0.05, v = 1.0;
  for (int i = 0; i < n; ++i) m.add_particle(vec<2>(2 * r * i, 0), r, 2500.0, 0);
  for (int i = 0; i + 1 < n; ++i) m.bond(i, i + 1);
  for (int i = 0; i < n; ++i) m.particles.v[i] = vec<2>(i < n / 2 ? -v : v, 0);
  m.use_stable_time_step();
  energy_budget<2> budget(10);
  const double k0 = m.kinetic_energy();
  m.run_until(0.02, budget);
  int intact = 0;
  for (bpcm::index h = 0; h < m.history().size(); ++h)
    intact += brittle_mohr_coulomb::intact<2>(m.history().state(h)) ? 1 : 0;
  const energy_row& r0 = budget.current();
  INFO("intact bonds ", intact, " of ", n - 1, "; kinetic ", k0, " -> ",
       r0.kinetic_translation + r0.kinetic_rotation, " J; contacts took ", -r0.work_contacts,
       " J; residual ", r0.residual, " J of scale ", budget.scale(), " J");
  CHECK(intact < n - 1);  // a bond broke
  CHECK(intact > 0);      // not all of them
  CHECK(r0.kinetic_translation + r0.kinetic_rotation < k0);
  CHECK(-r0.work_contacts > 0.0);
  CHECK(std::abs(r0.residual) < 1e-9 * budget.scale());  // particles only: exact
}
