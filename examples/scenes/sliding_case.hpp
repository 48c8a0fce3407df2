#pragma once
/// \file
/// The sliding/rolling particle of the seed paper (Figs. 5–7): a fixed block with a slope of
/// angle θ, a particle of radius R placed on it at rest, gravity downward. Shared by the example
/// program and the particle tests.
///
/// Block: in 2D the triangle (0,0), (L,0), (0,H) whose hypotenuse is the slope (internal angle θ
/// at (L,0)); in 3D the tetrahedron (0,0,0), (L,0,−W), (L,0,W), (0,H,0) whose top face contains
/// the slope line z = 0, so that the particle stays on one face (no shear history is lost at an
/// internal edge). The particle starts exactly touching the slope (zero overlap), is settled
/// into its contact with local damping before the clock starts (so the normal load and the
/// shear spring carry gravity from t = 0 instead of ringing up from zero), and s is the
/// displacement of its centre along the slope direction from that settled position. The
/// gravity-loaded equilibrium overlap (m g cosθ/K_n ≈ 0.3 µm here) is normal to the slope and so
/// does not enter s.

#include <bpcm/law/brittle_mohr_coulomb.hpp>
#include <bpcm/law/viscous_damping.hpp>
#include <bpcm/solve/dem_system.hpp>
#include <cmath>
#include <numbers>
#include <vector>

namespace sliding {

struct options {
  int dim = 2;
  double slope_deg = 30.0;
  double friction_deg = 20.0;
  bool rotation = false;
  double duration = 2.0;
  double radius = 0.5;
  double density = 2500.0;
  double young = 30e9;
  double poisson = 0.25;
  double g = 9.8;
  double settle = 0.02;           ///< settling time before t = 0 (s)
  double safety = 0.2;            ///< time step = safety × stable estimate
  double restitution = 1.0;       ///< viscous normal damping during the run (1: none)
  double sample_interval = 0.01;  ///< CSV row spacing (s)
};

struct sample {
  double t, s, s_analytic, v, omega;
};

/// Analytical motion (docs/theory.md §3.1): translational acceleration along the slope and angular
/// acceleration in the rolling sense.
struct analytic {
  double a = 0.0;
  double alpha = 0.0;
  bool rolling = false;
};

inline double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

inline analytic solution(const options& o) {
  const double th = radians(o.slope_deg), mu = std::tan(radians(o.friction_deg));
  const double k = o.dim == 2 ? 0.5 : 0.4;  // I = k m R²
  analytic out;
  if (!o.rotation) {
    out.a = mu >= std::tan(th) ? 0.0 : o.g * (std::sin(th) - mu * std::cos(th));
  } else if (mu >= k / (1.0 + k) * std::tan(th)) {
    out.rolling = true;
    out.a = o.g * std::sin(th) / (1.0 + k);
    out.alpha = out.a / o.radius;
  } else {
    out.a = o.g * (std::sin(th) - mu * std::cos(th));
    out.alpha = mu * o.g * std::cos(th) / (k * o.radius);
  }
  return out;
}

struct result {
  std::vector<sample> samples;
  double dt = 0.0;
  long steps = 0;
};

template <int D>
bpcm::simplex_mesh<D> slope_block(double slope_deg, double length) {
  const double th = radians(slope_deg);
  const double L = length * std::cos(th), H = length * std::sin(th);
  bpcm::simplex_mesh<D> m;
  if constexpr (D == 2) {
    m.nodes = {{0.0, 0.0}, {L, 0.0}, {0.0, H}};
    m.cells = {{0, 1, 2}};
  } else {
    const double W = length;
    m.nodes = {{0.0, 0.0, 0.0}, {L, 0.0, -W}, {L, 0.0, W}, {0.0, H, 0.0}};
    std::array<bpcm::index, 4> c{0, 1, 2, 3};
    const double v6 =
        (m.nodes[1] - m.nodes[0]).cross(m.nodes[2] - m.nodes[0]).dot(m.nodes[3] - m.nodes[0]);
    if (v6 < 0.0) std::swap(c[1], c[2]);
    m.cells = {c};
  }
  return m;
}

/// Runs one case; `progress(t)` is called at every sample.
template <int D, class Progress>
result run(const options& o, Progress&& progress) {
  using system = bpcm::dem_system<D, bpcm::brittle_mohr_coulomb, bpcm::viscous_normal_damping>;
  const double th = radians(o.slope_deg);
  const analytic exact = solution(o);
  // Slope long enough for the fastest case (no friction) plus margins at both ends.
  const double reach = 0.5 * o.g * std::sin(th) * o.duration * o.duration;
  const double start = 4.0 * o.radius;
  const double length = start + 1.1 * reach + 4.0 * o.radius;

  system sys{bpcm::viscous_normal_damping(o.restitution)};
  sys.lock_rotation = !o.rotation;
  bpcm::vec<D> down = bpcm::vec<D>::Zero(), normal = bpcm::vec<D>::Zero(),
               gravity = bpcm::vec<D>::Zero();
  down[0] = std::cos(th);
  down[1] = -std::sin(th);
  normal[0] = std::sin(th);
  normal[1] = std::cos(th);
  gravity[1] = -o.g;
  sys.gravity = gravity;

  const bpcm::simplex_mesh<D> block = slope_block<D>(o.slope_deg, length);
  sys.add_block(block, 1);
  const bpcm::vec<D> top = block.nodes.back();
  const bpcm::index p =
      sys.particles.add(top + start * down + o.radius * normal, o.radius, o.density, 0);

  bpcm::contact_material rock;
  rock.young = o.young;
  rock.poisson = o.poisson;
  rock.friction_deg = o.friction_deg;
  sys.set_contact(0, 1, bpcm::brittle_mohr_coulomb::particle_block(rock, rock));
  sys.use_stable_time_step(o.safety);
  sys.settle(o.settle);

  bpcm::vec<D> axis;  // rolling sense: ω = (v/R) n × d for rolling down the slope
  double axis2 = 0.0;
  if constexpr (D == 3) {
    axis = normal.cross(down);
  } else {
    axis2 = normal.x() * down.y() - normal.y() * down.x();
  }
  const bpcm::vec<D> x0 = sys.particles.x[p];
  result out;
  out.dt = sys.time_step();
  auto record = [&] {
    const double t = sys.time;
    double omega;
    if constexpr (D == 3) {
      omega = sys.particles.w[p].dot(axis);
    } else {
      omega = sys.particles.w[p] * axis2;
    }
    out.samples.push_back({t, (sys.particles.x[p] - x0).dot(down), 0.5 * exact.a * t * t,
                           sys.particles.v[p].dot(down), omega});
    progress(t);
  };
  record();
  double next = o.sample_interval;
  while (sys.time < o.duration - 0.5 * out.dt) {
    sys.step();
    ++out.steps;
    if (sys.time >= next - 0.5 * out.dt) {
      record();
      next += o.sample_interval;
    }
  }
  return out;
}

template <int D>
result run(const options& o) {
  return run<D>(o, [](double) {});
}

/// The sample nearest to time t.
inline const sample& at(const result& r, double t) {
  const sample* best = &r.samples.front();
  for (const auto& s : r.samples)
    if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
  return *best;
}

}  // namespace sliding
