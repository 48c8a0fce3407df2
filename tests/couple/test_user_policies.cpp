// Every role of model<Config> filled by a user type defined outside the library: a block law
// whose strength holds far past the strain at which a user criterion replaces the element, an
// element-independent contact law (linear spring, Coulomb friction), a generation strategy of
// two particles per element and a maximum principal strain criterion. One free triangle is
// stretched until the user criterion replaces it by the user strategy's two particles.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <bpcm/block.hpp>
#include <bpcm/couple.hpp>
#include <bpcm/law.hpp>
#include <bpcm/solve/model.hpp>

namespace user_policies {

/// Plane-strain isotropic elasticity that remembers its total strain; its strength drops to
/// zero only at a strain of `softening_strain`.
struct strain_memory_law {
  struct params {
    double lambda = 0.0, mu = 0.0;
    double strength = 0.0;          ///< cohesion and tensile strength while intact (Pa)
    double softening_strain = 0.0;  ///< the total strain norm at which the strength is lost
    double criterion_strain = 0.0;  ///< read by max_principal_strain
  };
  struct state {
    bpcm::voigt strain = bpcm::voigt::Zero();  ///< total strain, Voigt (engineering shear)
  };
  static state initial_state(const params&) { return {}; }
  static void update(const params& p, state& s, bpcm::voigt& stress, const bpcm::voigt& de) {
    s.strain += de;
    const double tr = de[0] + de[1] + de[2];
    for (int k = 0; k < 3; ++k) stress[k] += p.lambda * tr + 2.0 * p.mu * de[k];
    for (int k = 3; k < 6; ++k) stress[k] += p.mu * de[k];
  }
  static double strength(const params& p, const state& s) {
    return s.strain.norm() < p.softening_strain ? p.strength : 0.0;
  }
  static double cohesion(const params& p, const state& s) { return strength(p, s); }
  static double tensile_strength(const params& p, const state& s) { return strength(p, s); }
  static double p_wave_modulus(const params& p) { return p.lambda + 2.0 * p.mu; }
};

/// A linear spring with Coulomb friction; it never looks at what the bodies are.
struct coulomb_spring {
  struct params {
    double kn = 0.0, kt = 0.0, friction = 0.0;
  };
  template <int D>
  struct state {
    bpcm::vec<D> shear = bpcm::vec<D>::Zero();
  };
  template <int D>
  static bpcm::contact_stiffness stiffness(const params& p, const bpcm::contact_kinematics<D>&) {
    return {p.kn, p.kt};
  }
  template <int D>
  static bpcm::contact_force<D> force(const params& p, state<D>& s,
                                      const bpcm::contact_kinematics<D>& k) {
    const bpcm::vec<D> n = k.normal;
    const bpcm::vec<D> dut = k.du - k.du.dot(n) * n;
    s.shear = (s.shear - s.shear.dot(n) * n) + dut;
    const double fn = std::max(p.kn * k.overlap, 0.0);
    bpcm::vec<D> ft = -p.kt * s.shear;
    const double limit = p.friction * fn;
    if (ft.norm() > limit) {
      ft *= limit / ft.norm();
      s.shear = p.kt > 0.0 ? bpcm::vec<D>(-ft / p.kt) : bpcm::vec<D>::Zero();
    }
    bpcm::contact_force<D> f;
    f.force = fn * n + ft;
    f.normal = fn;
    return f;
  }
};

/// Two equal particles on either side of the centroid along x, at the element's velocity field:
/// together they carry the element's mass and linear momentum.
struct twin_particles {
  struct params {
    double radius_ratio = 0.3;  ///< of the inscribed radius
  };
  template <int D>
  static void generate(const params& p, const bpcm::element_snapshot<D>& e, std::mt19937_64&,
                       std::vector<bpcm::spawned_particle<D>>& out) {
    const bpcm::vec<D> c = e.centroid();
    double inscribed = 1e300;
    for (int k = 0; k <= D; ++k) {
      // Distance from the centroid to the side opposite node k (2D).
      const bpcm::vec<D> a = e.x[(k + 1) % 3], b = e.x[(k + 2) % 3];
      const bpcm::vec<D> t = (b - a).normalized();
      const bpcm::vec<D> d = (c - a) - (c - a).dot(t) * t;
      inscribed = std::min(inscribed, d.norm());
    }
    const double r = p.radius_ratio * inscribed;
    bpcm::vec<D> offset = bpcm::vec<D>::Zero();
    offset[0] = 1.1 * r;
    const bpcm::vec<D> vc = e.velocity_at(c);
    for (double side : {-1.0, 1.0}) {
      bpcm::spawned_particle<D> s;
      s.x = c + side * offset;
      s.radius = r;
      s.mass = 0.5 * e.mass;
      // v_c ± ∇v·offset, so that the pair's momentum is m v_c to rounding.
      s.v = vc + side * (e.velocity_gradient() * offset);
      s.omega = bpcm::dimension<D>::zero_angular();
      s.stress = e.stress;
      s.element = e.element;
      out.push_back(s);
    }
  }
};

/// Replaces an element once its largest in-plane principal strain exceeds the law's
/// `criterion_strain`.
struct max_principal_strain {
  static double of(const bpcm::voigt& e) {
    const double exx = e[0], eyy = e[1], exy = 0.5 * e[5];
    return 0.5 * (exx + eyy) + std::sqrt(0.25 * (exx - eyy) * (exx - eyy) + exy * exy);
  }
  static bool failed(const bpcm::element_condition<strain_memory_law>& e) {
    return of(e.state.strain) > e.law.criterion_strain;
  }
};

struct user_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = strain_memory_law;
  using contact_law = coulomb_spring;
  using generation = twin_particles;
  using criterion = max_principal_strain;
};

static_assert(!bpcm::contact_law_traits<coulomb_spring, 2>::bondable);
static_assert(!bpcm::contact_law_traits<coulomb_spring, 2>::preloadable);
static_assert(!bpcm::block_law_traits<strain_memory_law>::elastic_moduli);
static_assert(std::is_same_v<bpcm::model<user_config>::criterion_type, max_principal_strain>);

}  // namespace user_policies

TEST_CASE(
    "user block law, contact law, generation and criterion: a stretched element is "
    "replaced by the user criterion into the user strategy's particles") {
  namespace up = user_policies;
  bpcm::model<up::user_config> m;
  bpcm::simplex_mesh<2> mesh;
  mesh.nodes = {bpcm::vec<2>(0.0, 0.0), bpcm::vec<2>(1.0, 0.0), bpcm::vec<2>(0.0, 1.0)};
  mesh.cells = {{0, 1, 2}};
  up::strain_memory_law::params law;
  law.lambda = 4e6;
  law.mu = 4e6;
  law.strength = 1e6;
  law.softening_strain = 0.5;
  law.criterion_strain = 2e-3;
  const double density = 2000.0;
  m.add_block(mesh, bpcm::block_material<up::strain_memory_law>{density, law}, 0);
  m.set_contact(0, 0, up::coulomb_spring::params{1e6, 5e5, 0.5});
  m.generation_params.radius_ratio = 0.3;
  // A uniform stretch rate along x on a drift: v = (2 x + 0.3, −0.2) m/s.
  for (bpcm::index i = 0; i < 3; ++i)
    m.blocks.nodes.v[i] = bpcm::vec<2>(2.0 * m.blocks.nodes.x[i][0] + 0.3, -0.2);
  const double element_mass = density * m.blocks.elements.volume0[0];
  double node_mass = 0.0;
  for (bpcm::index i = 0; i < 3; ++i) node_mass += m.blocks.nodes.m[i];
  CHECK(node_mass == doctest::Approx(element_mass).epsilon(1e-14));

  bpcm::vec<2> momentum_before = bpcm::vec<2>::Zero();
  bool default_would_replace = true;
  double strain_at_failure = 0.0;
  for (int n = 0; n < 20000 && m.replacements.empty(); ++n) {
    momentum_before.setZero();
    for (bpcm::index i = 0; i < 3; ++i)
      momentum_before += m.blocks.nodes.m[i] * m.blocks.nodes.v[i];
    // What the law's state holds before the step that replaces: the library's criterion would
    // not replace then or at any step before.
    const auto& s = m.blocks.elements.state[0];
    const bpcm::element_condition<up::strain_memory_law> c{0, law, s, m.blocks.elements.stress[0],
                                                           m.blocks.elements.volume0[0]};
    REQUIRE_FALSE(bpcm::strength_exhausted::failed(c));
    m.step();
    if (!m.replacements.empty()) {
      strain_at_failure = up::max_principal_strain::of(s.strain);
      default_would_replace = bpcm::strength_exhausted::failed(c);
    }
  }
  REQUIRE(m.replacements.size() == 1);
  // The user criterion decided: past its threshold, far below the law's softening strain, with
  // the strength intact (the library's criterion would not have replaced the element).
  CHECK(strain_at_failure > law.criterion_strain);
  CHECK(m.blocks.elements.state[0].strain.norm() < law.softening_strain);
  CHECK_FALSE(default_would_replace);
  CHECK(m.blocks.elements.alive[0] == 0);
  // The user strategy made the particles: two, equal halves, on either side of the centroid.
  REQUIRE(m.particles.size() == 2);
  CHECK(m.replacements[0].particle_count == 2);
  CHECK(m.particle_origin[0] == 0);
  CHECK(m.particle_origin[1] == 0);
  CHECK(m.particles.m[0] == m.particles.m[1]);
  CHECK(m.particles.r[0] == m.particles.r[1]);
  CHECK(m.particles.x[1][0] > m.particles.x[0][0]);
  // Mass: exactly the element's, and none left on the nodes.
  CHECK(m.particles.m[0] + m.particles.m[1] == element_mass);
  for (bpcm::index i = 0; i < 3; ++i) CHECK(m.blocks.nodes.m[i] == 0.0);
  // Linear momentum: the nodes' before the step (no external force: the step keeps it) is the
  // particles' after the replacement.
  const bpcm::vec<2> momentum_after =
      m.particles.m[0] * m.particles.v[0] + m.particles.m[1] * m.particles.v[1];
  CHECK((momentum_after - momentum_before).norm() <= 1e-12 * momentum_before.norm());
  // The run goes on with the user contact law alone.
  for (int n = 0; n < 10; ++n) m.step();
  CHECK(m.particles.size() == 2);
}
