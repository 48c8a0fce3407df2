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
/// Bounded radii (`random_cluster::params::min_radius_ratio`). A particle on its rock contacts (K =
/// E A_c/R by Eqs. 27–28, 2E per metre on a mass ∝ R² in 2D and πER on a mass ∝ R³ in 3D, and of
/// the same order between particles by Eqs. 24–26) has a stable step proportional to its radius, R
/// √(ρ/E), and the model takes the smallest step of all its bodies: the smallest particle of any
/// cluster sets Δt for everything. Eq. 22's mean falls as N^(−1/D) and its uniform range reaches
/// down to mean·(1 − √3·cov), 0.48 of the mean at cov 0.3: with the paper's 100 particles per
/// element a particle of a tenth of the element's inscribed radius can set the step (the right
/// triangle that is half of an 8.33 m × 3.33 m quad: radii from 0.101 m, inscribed radius 1.031 m).
/// A ratio q = min_radius_ratio > 0 bounds the radii from below by r_min = q × the inscribed radius
/// (the shortest distance from the centroid to the sides): where the range for `count` would reach
/// below r_min, the element gets fewer, larger particles, the largest count N' whose range (Eq. 22
/// for N', the same cov) stays above r_min. Eq. 22 holds for the N' particles made, Eq. 23 shares
/// the element's mass among them, and momentum, energy and mass centre are kept as for any cluster
/// (below). Where even one particle's range would reach below r_min (large cov and q: cov 0.3 in an
/// equilateral triangle from q ≈ 0.62), the element gets one particle of Eq. 22's radius itself: a
/// single particle has no distribution to sample; its ball has the element's measure and so the
/// rock's density (the inscribed ball of `single_particle` is 1.65 and 3.3 times as dense in a
/// regular triangle and tetrahedron); and that radius meets the bound: the inscribed ball about the
/// centroid lies inside the element, so it has less measure and a smaller radius (Eq. 22's radius
/// for one particle is 1.29× the inscribed radius in an equilateral triangle, 1.49× in a regular
/// tetrahedron, more in any other shape). Like the larger particles of any cluster it reaches
/// beyond the element's sides; its first contacts start from the Eq. 30 preload, not from that
/// overlap (docs/coupling.md, "Overlaps that predate a contact"). The default 0 bounds nothing: the
/// clusters are those of the unbounded policy, bit for bit.
///
/// Momentum and energy. The element's lumped mass leaves its nodes, each node taking m_e/(D+1)
/// with its velocity: the momentum removed is m_e·v(centroid), the kinetic energy removed the
/// lumped K_l = Σ_j ½ (m_e/(D+1)) |v_j|². Both policies keep the linear momentum exactly and
/// create no kinetic energy:
/// * the element's velocity field is linear, v(x) = v_c + ∇v (x − c), and its kinetic energy with
///   the element's true (consistent) mass distribution is K_c = ½ Σ_ij M_ij v_i·v_j with
///   M_ij = m_e (1 + δ_ij)/((D+1)(D+2)) (`consistent_kinetic_energy`). K_c ≤ K_l: the lumped
///   masses carry D + 2 times the element's true second moment about the centroid, so of the
///   energy of its rotation and deformation rates only 1/(D+2) is real (a rigidly spinning tri3
///   has ¼ of its lumped spin energy, a tet4 ⅕). K_l − K_c is a property of mass lumping, not of
///   replacement; the model books it apart (model::replacement_record::kinetic_lumping);
/// * the particles take Eq. 29's velocity at their centres and the element's rigid rotation rate
///   ω, the skew part of ∇v (the kinematic reading of Eq. 29); if their kinetic energy would then
///   exceed K_c, their velocities relative to v_c and their spins are scaled by one factor so
///   that it equals K_c (`limit_kinetic_energy`).
/// A single particle therefore keeps the translation energy ½ m_e |v_c|² and spins with the
/// element; the deformation rate's energy is lost, and of the element's spin angular momentum it
/// keeps the ratio of the inscribed ball's inertia to the element's (½ for an equilateral
/// triangle, ⅓ for a regular tetrahedron): keeping all of it with that smaller inertia would spin
/// the particle 8× (regular tri3) to 15× (regular tet4) faster than the element, more in slender
/// ones, and multiply the element's kinetic energy (11× for
/// a tri3 and 22× for a tet4 translating and spinning at 10 rad/s). A cluster samples the
/// element's velocity field at its particles and keeps close to K_c and to the consistent angular
/// momentum; the cap acts where its centres and its particles' own spins sample more inertia than
/// the element has.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <span>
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
  /// Kinetic energy of the lumped nodal masses m/(D+1): what leaves the nodes at replacement.
  double lumped_kinetic_energy() const {
    double k = 0.0;
    for (const auto& u : v) k += u.squaredNorm();
    return 0.5 * mass / (D + 1) * k;
  }
  /// Kinetic energy of the element's linear velocity field with its true mass distribution,
  /// ½ Σ_ij M_ij v_i·v_j with the consistent mass M_ij = m (1 + δ_ij)/((D+1)(D+2)). It is never
  /// above the lumped value (Cauchy–Schwarz: |Σ v_j|² ≤ (D+1) Σ |v_j|²) and equals it for a
  /// translation.
  double consistent_kinetic_energy() const {
    double k = 0.0;
    vec<D> sum = vec<D>::Zero();
    for (const auto& u : v) k += u.squaredNorm(), sum += u;
    return 0.5 * mass / ((D + 1) * (D + 2)) * (k + sum.squaredNorm());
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

/// Kinetic energy of spawned particles, ½ m |v|² + ½ I ω² with I = inertia_factor m r².
template <int D>
double kinetic_energy(std::span<const spawned_particle<D>> ps) {
  double k = 0.0;
  for (const auto& p : ps)
    k += 0.5 * p.mass *
         (p.v.squaredNorm() +
          dimension<D>::inertia_factor * p.radius * p.radius * dimension<D>::squared_norm(p.omega));
  return k;
}

/// Scales the particles' velocities relative to `vc` and their spins by one factor, if needed,
/// so that their kinetic energy does not exceed `limit`; their momentum is kept when their
/// mass-weighted mean velocity is `vc` (the relative velocities then sum to zero).
template <int D>
void limit_kinetic_energy(std::span<spawned_particle<D>> ps, const vec<D>& vc, double limit) {
  double mass = 0.0;
  for (const auto& p : ps) mass += p.mass;
  const double translation = 0.5 * mass * vc.squaredNorm();
  const double relative = kinetic_energy<D>(ps) - translation;
  const double room = std::max(limit - translation, 0.0);
  if (relative <= room) return;
  const double s = std::sqrt(room / relative);
  for (auto& p : ps) {
    p.v = vc + s * (p.v - vc);
    p.omega = s * p.omega;
  }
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
    // Eq. 29's velocity and the element's rotation rate, within the element's true kinetic
    // energy (see the file comment).
    out.push_back({c, r, e.mass, vc, e.spin(), e.stress, e.element});
    detail::limit_kinetic_energy<D>(std::span(out).last(1), vc, e.consistent_kinetic_energy());
  }
};

/// A random cluster of `count` particles per failed element (Eqs. 22–23), fewer and larger where
/// `min_radius_ratio` bounds the radii.
struct random_cluster {
  struct params {
    int count = 100;          ///< particles per element (the paper uses 100)
    double radius_cov = 0.3;  ///< coefficient of variation of the uniform radius distribution
    int relax_sweeps = 60;    ///< separation sweeps ("little overlap")
    double inside = 0.5;      ///< centres stay at least inside × R inside the element
    /// Smallest radius allowed, as a fraction of the element's inscribed radius (the shortest
    /// distance from its centroid to its sides), in [0, 1). Where Eq. 22's range for `count`
    /// would reach below it, the element gets fewer, larger particles (see the file comment);
    /// 0 bounds nothing.
    double min_radius_ratio = 0.0;
  };

  /// Throws a bpcm::error naming the first parameter out of its range.
  static void check(const params& p) {
    require(p.count > 0, "random_cluster: the particle count must be positive, got ", p.count);
    require(p.radius_cov >= 0.0 && p.radius_cov < 1.0 / std::sqrt(3.0),
            "random_cluster: radius coefficient of variation must lie in [0, 0.577), got ",
            p.radius_cov);
    require(p.min_radius_ratio >= 0.0 && p.min_radius_ratio < 1.0,
            "random_cluster: the smallest radius as a fraction of the inscribed radius "
            "(min_radius_ratio) must lie in [0, 1), got ",
            p.min_radius_ratio);
  }

  /// Eq. 22: the mean radius of `n` particles that share an element of measure `measure`.
  template <int D>
  static double eq22_mean(double measure, int n) {
    return D == 2 ? std::sqrt(measure / (std::numbers::pi * n))
                  : std::cbrt(3.0 * measure / (4.0 * std::numbers::pi * n));
  }

  /// The number of particles a `p` cluster puts in an element of measure `measure` and
  /// inscribed radius `inradius`: p.count, or fewer where the lower end of Eq. 22's range,
  /// mean·(1 − √3·cov), would fall below min_radius_ratio × inradius — then the largest count
  /// whose lower end does not, at least 1.
  template <int D>
  static int particle_count(const params& p, double measure, double inradius) {
    check(p);
    if (!(p.min_radius_ratio > 0.0)) return p.count;
    const double r_min = p.min_radius_ratio * inradius;
    auto lowest = [&](int n) {
      const double mean = eq22_mean<D>(measure, n);
      return mean - std::sqrt(3.0) * p.radius_cov * mean;  // as generate() draws them
    };
    if (lowest(p.count) >= r_min) return p.count;
    // Eq. 22 inverted for the count whose lower end is r_min, then settled on the exact test
    // (the lower end falls as the count grows).
    const double f = 1.0 - std::sqrt(3.0) * p.radius_cov;
    const double estimate = f > 0.0 ? measure / dimension<D>::ball_volume(r_min / f) : 1.0;
    int n = static_cast<int>(std::clamp(std::floor(estimate), 1.0, double(p.count)));
    while (n < p.count && lowest(n + 1) >= r_min) ++n;
    while (n > 1 && lowest(n) < r_min) --n;
    return n;
  }

  template <int D, class Rng>
  static void generate(const params& p, const element_snapshot<D>& e, Rng& rng,
                       std::vector<spawned_particle<D>>& out) {
    detail::check_snapshot(e);
    const double measure = e.measure();
    const double inradius = e.inner_distance(e.centroid());
    // The count, reduced where the radius bound asks for it, and Eq. 22's mean radius for it.
    const int count = particle_count<D>(p, measure, inradius);
    const double mean = eq22_mean<D>(measure, count);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double half = std::sqrt(3.0) * p.radius_cov * mean;
    // One particle whose range would still reach below the bound takes Eq. 22's radius itself,
    // which always meets it (see the file comment).
    if (count < p.count && mean - half < p.min_radius_ratio * inradius) half = 0.0;
    std::vector<double> r(count);
    for (auto& ri : r) ri = mean - half + 2.0 * half * unit(rng);
    // Centres uniform in the simplex (sorted-uniform barycentric coordinates), kept inside.
    std::vector<vec<D>> c(count);
    for (int i = 0; i < count; ++i) {
      std::array<double, D + 2> cut;
      cut[0] = 0.0;
      cut[D + 1] = 1.0;
      for (int k = 1; k <= D; ++k) cut[k] = unit(rng);
      std::sort(cut.begin(), cut.end());
      c[i].setZero();
      for (int k = 0; k <= D; ++k) c[i] += (cut[k + 1] - cut[k]) * e.x[k];
    }
    auto keep_inside = [&](int i) {
      const double margin = std::min(p.inside * r[i], 0.9 * inradius);
      for (int f = 0; f <= D; ++f) {
        const auto [n, off] = e.facet_plane(f);
        const double excess = n.dot(c[i]) - (off - margin);
        if (excess > 0.0) c[i] -= excess * n;
      }
    };
    for (int i = 0; i < count; ++i) keep_inside(i);
    std::vector<vec<D>> shift(count);
    for (int sweep = 0; sweep < p.relax_sweeps; ++sweep) {
      for (auto& s : shift) s.setZero();
      for (int i = 0; i < count; ++i)
        for (int j = i + 1; j < count; ++j) {
          const vec<D> d = c[j] - c[i];
          const double dist = d.norm(), overlap = r[i] + r[j] - dist;
          if (overlap <= 0.0 || dist == 0.0) continue;
          shift[i] -= 0.25 * overlap * d / dist;
          shift[j] += 0.25 * overlap * d / dist;
        }
      for (int i = 0; i < count; ++i) {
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
      for (int i = 0; i < count; ++i) mass_centre += dimension<D>::ball_volume(r[i]) / total * c[i];
      const vec<D> offset = e.centroid() - mass_centre;
      if (offset.norm() <= 1e-14 * size) break;
      for (int i = 0; i < count; ++i) {
        c[i] += offset;
        keep_inside(i);
      }
    }
    // Eq. 29 velocities plus the uniform correction that conserves linear momentum exactly
    // (round-off only, now that the mass centre is the centroid: the shape functions are linear).
    const vec<D> v_centroid = e.velocity_at(e.centroid());
    vec<D> momentum = vec<D>::Zero();
    const std::size_t first = out.size();
    for (int i = 0; i < count; ++i) {
      const double m = dimension<D>::ball_volume(r[i]) / total * e.mass;
      const vec<D> vi = e.velocity_at(c[i]);
      momentum += m * vi;
      out.push_back({c[i], r[i], m, vi, e.spin(), e.stress, e.element});
    }
    const vec<D> correction = v_centroid - momentum / e.mass;
    for (std::size_t i = first; i < out.size(); ++i) out[i].v += correction;
    detail::limit_kinetic_energy<D>(std::span(out).subspan(first), v_centroid,
                                    e.consistent_kinetic_energy());
  }
};

}  // namespace bpcm
