// The batched (SIMD-lane) particle-pair kernel of law/contact_batch.hpp against the scalar
// path: the same geometry (normal a → b, lever arms to the middle of the overlap), the same
// relative velocity at the contact point (Eq. 15), the same linear spring–dashpot law with its
// Coulomb limit, and the same torques, lane by lane, for sticking and sliding contacts.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <bpcm/law.hpp>
#include <random>

using namespace bpcm;

namespace {

template <int D>
angular<D> random_spin(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  if constexpr (D == 2) {
    return u(rng);
  } else {
    return angular<D>(u(rng), u(rng), u(rng));
  }
}

template <int D>
double spin_component(const angular<D>& w, int k) {
  if constexpr (D == 2) {
    (void)k;
    return w;
  } else {
    return w[k];
  }
}

template <int D>
void check_batch_against_scalar() {
  constexpr std::size_t lanes_n = 64;
  using law = linear_spring_dashpot;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> radius(0.4, 0.6);
  const double dt = 1e-4;
  const law::params p(2e5, 2e5 * 2.0 / 7.0, 50.0, 10.0, 0.5);

  pair_batch<D, lanes_n> batch;
  law::lanes<D, lanes_n> l;
  batch.size = lanes_n;
  batch.dt = dt;
  struct lane_input {
    vec<D> xa, xb, va, vb;
    angular<D> wa, wb;
    double ra, rb, m;
    law::state<D> state;
  };
  std::vector<lane_input> in(lanes_n);
  for (std::size_t i = 0; i < lanes_n; ++i) {
    lane_input& c = in[i];
    c.ra = radius(rng);
    c.rb = radius(rng);
    c.xa = vec<D>::Random();
    vec<D> dir = vec<D>::Random().normalized();
    // Overlaps up to 2 % of the radii; half the lanes carry a large shear history (they slide).
    c.xb = c.xa + dir * (c.ra + c.rb) * (1.0 - 0.02 * std::abs(u(rng)));
    c.va = vec<D>::Random();
    c.vb = vec<D>::Random();
    c.wa = random_spin<D>(rng);
    c.wb = random_spin<D>(rng);
    c.m = 0.5 + 0.5 * std::abs(u(rng));
    c.state.shear = vec<D>::Random() * (i % 2 ? 1e-1 : 1e-6);
    for (int k = 0; k < D; ++k) {
      batch.d[k][i] = c.xb[k] - c.xa[k];
      batch.dv[k][i] = c.vb[k] - c.va[k];
    }
    for (int k = 0; k < spin_components<D>; ++k) {
      batch.wa[k][i] = spin_component<D>(c.wa, k);
      batch.wb[k][i] = spin_component<D>(c.wb, k);
    }
    batch.ra[i] = c.ra;
    batch.rb[i] = c.rb;
    batch.mass[i] = c.m;
    batch.cn[i] = 0.0;
    law::load<D>(l, i, p, c.state);
  }
  evaluate_pair_batch<law>(batch, l);

  int sliding = 0, sticking = 0;
  for (std::size_t i = 0; i < lanes_n; ++i) {
    lane_input& c = in[i];
    // The scalar path, written out as solve/dem_system.hpp's narrow phase and kinematics do.
    const vec<D> d = c.xb - c.xa;
    const double dist = d.norm();
    const vec<D> n = d / dist;
    const double gap = dist - c.ra - c.rb;
    const vec<D> point = c.xa + (c.ra + 0.5 * gap) * n;
    const vec<D> arm_a = point - c.xa, arm_b = point - c.xb;
    contact_kinematics<D> k;
    k.normal = n;
    k.overlap = -gap;
    k.dt = dt;
    k.du = ((c.vb + dimension<D>::spin_velocity(c.wb, arm_b)) -
            (c.va + dimension<D>::spin_velocity(c.wa, arm_a))) *
           dt;
    k.reduced_mass = c.m;
    law::state<D> s = c.state;
    const contact_force<D> f = law::force<D>(p, s, k);
    const angular<D> ta = dimension<D>::torque(arm_a, (-f.force).eval());
    const angular<D> tb = dimension<D>::torque(arm_b, f.force);

    const double scale = f.force.norm();
    for (int q = 0; q < D; ++q) {
      CHECK(std::abs(batch.force[q][i] - f.force[q]) <= 1e-12 * scale);
    }
    CHECK(batch.normal_force[i] == test::rel(f.normal).epsilon(1e-12));
    law::state<D> sb;
    contact_force<D> fb;
    law::store<D>(l, i, sb, fb);
    CHECK((sb.shear - s.shear).norm() <= 1e-12 * s.shear.norm());
    CHECK(fb.stiffness.normal == p.kn);
    const double torque_scale = scale * (c.ra + c.rb);
    for (int q = 0; q < spin_components<D>; ++q) {
      CHECK(std::abs(batch.torque_a[q][i] - spin_component<D>(ta, q)) <= 1e-12 * torque_scale);
      CHECK(std::abs(batch.torque_b[q][i] - spin_component<D>(tb, q)) <= 1e-12 * torque_scale);
    }
    // Which lanes slid: |F_t| at the Coulomb limit μ|F_n|.
    const double ft = (f.force - f.normal * n).norm();
    if (std::abs(ft - p.mu * std::abs(f.normal)) <= 1e-9 * scale) {
      ++sliding;
    } else {
      CHECK(ft < p.mu * std::abs(f.normal));
      ++sticking;
    }
  }
  // Both branches of the branch-free friction limit were exercised.
  CHECK(sliding > 8);
  CHECK(sticking > 8);
}

}  // namespace

TEST_CASE("batched pair kernel equals the scalar linear spring-dashpot path, 2D and 3D") {
  check_batch_against_scalar<2>();
  check_batch_against_scalar<3>();
}
