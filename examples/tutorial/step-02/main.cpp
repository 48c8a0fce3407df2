// Tutorial step 2: an elastic block under its own weight.
//
// A column of height H stands on a rigid base; its sides slide freely on smooth walls (rollers),
// so every horizontal line moves down as a whole and the problem is one-dimensional. At rest the
// column carries its weight above each height y,
//
//   σ_yy(y) = −ρ g (H − y)   (tension positive),   u_y(H) = −ρ g H² / (2 M),
//
// where M = K + 4G/3 is the constrained (oedometric) modulus: no lateral strain, and plane strain
// in z. This program loads the column by gravity, lets it come to rest under damping and checks
// the settlement of its top and the stress at its foot against these closed forms (1 %).
#include <bpcm/bpcm.hpp>
#include <cmath>
#include <cstdio>

// The block law is Hooke's law (seed paper Eq. 11, the elastic part of Eqs. 11–14). `damping`
// is an optional role: local (Cundall) damping, F_damp = −α |F| sign(v) on every node
// (docs/theory.md §2.2), which removes kinetic energy without changing the static solution: the
// usual way to reach equilibrium with an explicit dynamic code.
struct column_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
  using damping = bpcm::local_damping;
};

int main() {
  const double width = 0.2, height = 1.0, rho = 2000.0, g = 9.81;
  const bpcm::elastic_moduli elastic = bpcm::elastic_moduli::from_young_poisson(1e7, 0.25);

  // The damping policy is passed to the model as a value: α = 0.7.
  bpcm::model<column_config> m(/*seed*/ 1, bpcm::local_damping(0.7));

  // A structured mesh: 4 × 20 rectangles, each cut into two triangles (tri3, constant strain).
  const int nx = 4, ny = 20;
  const auto mesh = bpcm::structured_rectangle({0.0, 0.0}, {width, height}, nx, ny);
  const bpcm::index column = m.add_block(mesh, {rho, {elastic}}, 0);

  // Boundary conditions are prescribed velocities on node components (block/node_store.hpp):
  // the base is held in both directions, the sides in x only.
  auto& nodes = m.blocks.nodes;
  const auto& body = m.blocks.bodies[column];
  for (bpcm::index n = body.first_node; n < body.first_node + body.node_count; ++n) {
    const bpcm::vec<2>& x = nodes.x[n];
    if (x.y() < 1e-9)
      nodes.prescribe(n);
    else if (x.x() < 1e-9 || x.x() > width - 1e-9)
      nodes.prescribe_component(n, 0, 0.0);
  }
  m.set_gravity({0.0, -g});
  m.use_stable_time_step();  // here set by the elements: a fraction of h / c_p

  // The column's first period is 4H/c_p ≈ 0.05 s; with damping 1 s is enough to come to rest.
  m.run_until(1.0);

  // The settlement of the top: the mean over the top nodes (they move together).
  double top = 0.0;
  int count = 0;
  for (bpcm::index n = body.first_node; n < body.first_node + body.node_count; ++n)
    if (nodes.x0[n].y() > height - 1e-9) {
      top += nodes.x[n].y() - nodes.x0[n].y();
      ++count;
    }
  top /= count;
  const double modulus = elastic.bulk + 4.0 * elastic.shear / 3.0;
  const double top_exact = -rho * g * height * height / (2.0 * modulus);

  // The stress of the elements of the lowest row, at their centroids' height (Voigt order xx,
  // yy, zz, yz, zx, xy: σ_yy is entry 1). A constant-strain element carries the mean stress of
  // its rows, so its centroid is where to compare.
  double worst_stress = 0.0;
  for (bpcm::index e = body.first_element; e < body.first_element + 2 * nx; ++e) {
    const auto c = m.blocks.coordinates(e);
    const double yc = (c[0].y() + c[1].y() + c[2].y()) / 3.0;
    const double exact = -rho * g * (height - yc);
    worst_stress =
        std::max(worst_stress, std::abs(m.blocks.elements.stress[e][1] - exact) / std::abs(exact));
  }
  const double top_error = std::abs(top - top_exact) / std::abs(top_exact);
  std::printf(
      "step-02: %lld steps; top settles %.4e m (closed form %.4e m, error %.2e); foot stress "
      "error %.2e, kinetic energy %.2e J\n",
      m.step_count, top, top_exact, top_error, worst_stress, m.kinetic_energy());
  return top_error < 0.01 && worst_stress < 0.01 ? 0 : 1;
}
