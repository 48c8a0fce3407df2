#pragma once
/// \file
/// Particle–block replacement (seed paper §3.3): an element whose cohesion or tensile strength
/// has reached zero is deleted and particles appear in its place, inheriting its mass (Eq. 23),
/// velocity (Eq. 29), stress (for the contact forces of Eq. 30) and strength.
///
/// Two generation policies model the `generation_strategy` concept (core/concepts.hpp):
/// * `single_particle`: one particle at the centroid with the inscribed radius (the shortest
///   distance from the centroid to the element's sides) and the element's whole mass;
/// * `random_cluster`: N particles with centres inside the element, radii uniform about the mean
///   of Eq. 22 with a given coefficient of variation, separated by a few relaxation sweeps so that
///   they overlap little, masses by Eq. 23 so the cluster weighs exactly what the element did.
///
/// Momentum. The element's lumped mass leaves its nodes, each node taking m_e/(D+1) with its
/// velocity, so the momentum removed is m_e·v(centroid). A single particle at the centroid with
/// v = Σ N_j v_j (Eq. 29) carries exactly that. A cluster's mass centre differs slightly from the
/// centroid before a final uniform shift puts it there; the cluster gets Eq. 29 plus one uniform
/// correction that makes Σ m_i v_i equal m_e·v(centroid) to round-off. The spin of a single
/// particle is chosen so that the angular momentum the nodes carried about the centroid, Σ_j
/// (m_e/(D+1)) (x_j − x_c) × (v_j − v_c), is kept: total angular momentum is then conserved
/// exactly. Cluster particles spin with the element's rigid rotation rate, the skew part of the
/// velocity gradient.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

/// What a generation policy needs to know of the element being replaced.
template <int D>
struct element_snapshot {
  index element = no_index;
  std::array<vec<D>, D + 1> x;  ///< node positions
  std::array<vec<D>, D + 1> v;  ///< node velocities
  double mass = 0.0;            ///< element mass (its lumped share on its nodes)
  voigt stress = voigt::Zero();

  vec<D> centroid() const {
    vec<D> c = vec<D>::Zero();
    for (const auto& p : x) c += p;
    return c / (D + 1);
  }
  /// Signed measure (area in 2D, volume in 3D).
  double measure() const {
    mat<D> J;
    for (int k = 0; k < D; ++k) J.col(k) = x[k + 1] - x[0];
    return J.determinant() / (D == 2 ? 2.0 : 6.0);
  }
  /// Barycentric coordinates (the linear shape functions) of point p.
  std::array<double, D + 1> shape(const vec<D>& p) const {
    mat<D> J;
    for (int k = 0; k < D; ++k) J.col(k) = x[k + 1] - x[0];
    const vec<D> l = J.partialPivLu().solve(p - x[0]);
    std::array<double, D + 1> n;
    n[0] = 1.0 - l.sum();
    for (int k = 0; k < D; ++k) n[k + 1] = l[k];
    return n;
  }
  /// Eq. 29: the element's velocity at point p.
  vec<D> velocity_at(const vec<D>& p) const {
    const auto n = shape(p);
    vec<D> u = vec<D>::Zero();
    for (int j = 0; j <= D; ++j) u += n[j] * v[j];
    return u;
  }
  /// Velocity gradient ∇v (constant over the element).
  mat<D> velocity_gradient() const {
    mat<D> J, V;
    for (int k = 0; k < D; ++k) J.col(k) = x[k + 1] - x[0], V.col(k) = v[k + 1] - v[0];
    return V * J.inverse();
  }
  /// Rigid rotation rate: the skew part of the velocity gradient.
  angular<D> spin() const {
    const mat<D> g = velocity_gradient();
    if constexpr (D == 2) {
      return 0.5 * (g(1, 0) - g(0, 1));
    } else {
      return 0.5 * vec<3>(g(2, 1) - g(1, 2), g(0, 2) - g(2, 0), g(1, 0) - g(0, 1));
    }
  }
  /// Unit outward normal and plane offset of facet f (opposite node f): n·y = offset on it.
  std::pair<vec<D>, double> facet_plane(int f) const {
    std::array<vec<D>, D> c;
    for (int i = 0, k = 0; i <= D; ++i)
      if (i != f) c[k++] = x[i];
    vec<D> n;
    if constexpr (D == 2) {
      const vec<D> t = c[1] - c[0];
      n = vec<D>(t.y(), -t.x()).normalized();
    } else {
      n = (c[1] - c[0]).cross(c[2] - c[0]).normalized();
    }
    if (n.dot(x[f] - c[0]) > 0.0) n = -n;
    return {n, n.dot(c[0])};
  }
  /// Measure of facet f (opposite node f): its length in 2D, its area in 3D.
  double facet_measure(int f) const {
    std::array<vec<D>, D> c;
    for (int i = 0, k = 0; i <= D; ++i)
      if (i != f) c[k++] = x[i];
    if constexpr (D == 2) {
      return (c[1] - c[0]).norm();
    } else {
      return 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
    }
  }
  /// Distance from p to the nearest side (positive inside).
  double inner_distance(const vec<D>& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (int f = 0; f <= D; ++f) {
      const auto [n, off] = facet_plane(f);
      d = std::min(d, off - n.dot(p));
    }
    return d;
  }
};

/// A particle made from a deleted element.
template <int D>
struct spawned_particle {
  vec<D> x;
  double radius;
  double mass;
  vec<D> v;
  angular<D> omega;
  voigt stress;   ///< the element's stress, for the initial contact forces of Eq. 30
  index element;  ///< where it came from
};

namespace detail {
template <int D>
void check_snapshot(const element_snapshot<D>& e) {
  require(e.mass > 0.0 && std::isfinite(e.mass), "replacement: element ", e.element, " has mass ",
          e.mass);
  require(e.measure() > 0.0, "replacement: element ", e.element,
          " is degenerate or inverted (measure ", e.measure(), ")");
}
}  // namespace detail

/// One inscribed particle per failed element.
struct single_particle {
  struct params {};

  template <int D, class Rng>
  static void generate(const params&, const element_snapshot<D>& e, Rng&,
                       std::vector<spawned_particle<D>>& out) {
    detail::check_snapshot(e);
    const vec<D> c = e.centroid();
    const double r = e.inner_distance(c);  // the shortest distance to the sides
    const vec<D> vc = e.velocity_at(c);
    // Spin that keeps the nodes' angular momentum about the centroid (see the file comment).
    const double share = e.mass / (D + 1);
    angular<D> l = dimension<D>::zero_angular();
    for (int j = 0; j <= D; ++j) l += share * dimension<D>::torque(e.x[j] - c, e.v[j] - vc);
    const double inertia = dimension<D>::inertia_factor * e.mass * r * r;
    out.push_back({c, r, e.mass, vc, l / inertia, e.stress, e.element});
  }
};

/// A random cluster of `count` particles per failed element (Eqs. 22–23).
struct random_cluster {
  struct params {
    int count = 100;          ///< particles per element (the paper uses 100)
    double radius_cov = 0.3;  ///< coefficient of variation of the uniform radius distribution
    int relax_sweeps = 60;    ///< separation sweeps ("little overlap")
    double inside = 0.5;      ///< centres stay at least inside × R inside the element
  };

  template <int D, class Rng>
  static void generate(const params& p, const element_snapshot<D>& e, Rng& rng,
                       std::vector<spawned_particle<D>>& out) {
    detail::check_snapshot(e);
    require(p.count > 0, "random_cluster: the particle count must be positive, got ", p.count);
    require(p.radius_cov >= 0.0 && p.radius_cov < 1.0 / std::sqrt(3.0),
            "random_cluster: radius coefficient of variation must lie in [0, 0.577), got ",
            p.radius_cov);
    const double measure = e.measure();
    // Eq. 22: mean radius from the element measure and the particle count.
    const double mean = D == 2 ? std::sqrt(measure / (std::numbers::pi * p.count))
                               : std::cbrt(3.0 * measure / (4.0 * std::numbers::pi * p.count));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double half = std::sqrt(3.0) * p.radius_cov * mean;
    std::vector<double> r(p.count);
    for (auto& ri : r) ri = mean - half + 2.0 * half * unit(rng);
    // Centres uniform in the simplex (sorted-uniform barycentric coordinates), kept inside.
    std::vector<vec<D>> c(p.count);
    for (int i = 0; i < p.count; ++i) {
      std::array<double, D + 2> cut;
      cut[0] = 0.0;
      cut[D + 1] = 1.0;
      for (int k = 1; k <= D; ++k) cut[k] = unit(rng);
      std::sort(cut.begin(), cut.end());
      c[i].setZero();
      for (int k = 0; k <= D; ++k) c[i] += (cut[k + 1] - cut[k]) * e.x[k];
    }
    const double inradius = e.inner_distance(e.centroid());
    auto keep_inside = [&](int i) {
      const double margin = std::min(p.inside * r[i], 0.9 * inradius);
      for (int f = 0; f <= D; ++f) {
        const auto [n, off] = e.facet_plane(f);
        const double excess = n.dot(c[i]) - (off - margin);
        if (excess > 0.0) c[i] -= excess * n;
      }
    };
    for (int i = 0; i < p.count; ++i) keep_inside(i);
    std::vector<vec<D>> shift(p.count);
    for (int sweep = 0; sweep < p.relax_sweeps; ++sweep) {
      for (auto& s : shift) s.setZero();
      for (int i = 0; i < p.count; ++i)
        for (int j = i + 1; j < p.count; ++j) {
          const vec<D> d = c[j] - c[i];
          const double dist = d.norm(), overlap = r[i] + r[j] - dist;
          if (overlap <= 0.0 || dist == 0.0) continue;
          shift[i] -= 0.25 * overlap * d / dist;
          shift[j] += 0.25 * overlap * d / dist;
        }
      for (int i = 0; i < p.count; ++i) {
        c[i] += shift[i];
        keep_inside(i);
      }
    }
    // Eq. 23: masses in proportion to the particle measures.
    double total = 0.0;
    for (double ri : r) total += dimension<D>::ball_volume(ri);
    // The cluster's mass centre is put on the element's centroid by uniform shifts, each followed
    // by the inside constraint (a shift is small against the radii, and a few rounds settle
    // both): a cluster that sat higher than its element would gain potential energy at
    // replacement (the relaxation and the random radii move the mass centre).
    const double size = std::pow(measure, 1.0 / D);
    for (int round = 0; round < 100; ++round) {
      vec<D> mass_centre = vec<D>::Zero();
      for (int i = 0; i < p.count; ++i)
        mass_centre += dimension<D>::ball_volume(r[i]) / total * c[i];
      const vec<D> offset = e.centroid() - mass_centre;
      if (offset.norm() <= 1e-14 * size) break;
      for (int i = 0; i < p.count; ++i) {
        c[i] += offset;
        keep_inside(i);
      }
    }
    // Eq. 29 velocities plus the uniform correction that conserves linear momentum exactly
    // (round-off only, now that the mass centre is the centroid: the shape functions are linear).
    const vec<D> v_centroid = e.velocity_at(e.centroid());
    vec<D> momentum = vec<D>::Zero();
    const std::size_t first = out.size();
    for (int i = 0; i < p.count; ++i) {
      const double m = dimension<D>::ball_volume(r[i]) / total * e.mass;
      const vec<D> vi = e.velocity_at(c[i]);
      momentum += m * vi;
      out.push_back({c[i], r[i], m, vi, e.spin(), e.stress, e.element});
    }
    const vec<D> correction = v_centroid - momentum / e.mass;
    for (std::size_t i = first; i < out.size(); ++i) out[i].v += correction;
  }
};

}  // namespace bpcm
