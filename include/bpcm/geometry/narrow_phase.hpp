#pragma once
/// \file
/// Particle–block narrow-phase kernels, exactly as the seed paper's §2:
/// particle–point (Eq. 1), particle–edge with the projection condition and node weights
/// (Eqs. 3–5), particle–face through the face's local frame and inside test (Eqs. 6–10).
///
/// Every kernel returns the same `feature_hit`: unit normal from the block feature to the
/// particle centre, the gap (distance − R; negative is overlap), the contact point on the feature,
/// and the weights that spread a force on the feature's nodes (they sum to 1 and reproduce the
/// contact point, so forces and moments are conserved). A kernel returns std::nullopt when the
/// particle does not touch that feature within the tolerance `tol` (Eq. 2 bounds it; default 0).

#include <array>
#include <cmath>
#include <optional>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"

namespace bpcm {

enum class feature_kind : unsigned char { point = 0, edge = 1, face = 2 };

/// A contact between a particle and one feature (vertex, edge, face) of a block.
/// `weights[k]` belongs to node `local[k]` of the feature as it was passed to the kernel (for
/// particle_facet(): of the facet); only the first `node_count` (1 for a point, 2 for an edge,
/// 3 for a face) are meaningful.
template <int D>
struct feature_hit {
  vec<D> normal;
  vec<D> point;
  double gap;
  std::array<double, 3> weights{0.0, 0.0, 0.0};
  feature_kind kind;
  int node_count;
  std::array<int, 3> local{0, 1, 2};
};

namespace detail {
inline void check_particle(double radius, double tol) {
  require(std::isfinite(radius) && radius > 0.0, "particle radius must be positive, got ", radius);
  require(std::isfinite(tol) && tol >= 0.0, "contact tolerance must be >= 0, got ", tol);
}
}  // namespace detail

/// Eq. 1: d_ij ≤ R_i + tol. A centre exactly on the vertex has no defined normal; the kernel
/// then uses `fallback_normal` (e.g. the outward normal of the block facet), which must be unit.
template <int D>
std::optional<feature_hit<D>> particle_point(const vec<D>& centre, double radius,
                                             const vec<D>& vertex, double tol = 0.0,
                                             const vec<D>& fallback_normal = vec<D>::Zero()) {
  detail::check_particle(radius, tol);
  const vec<D> v = centre - vertex;
  const double d = v.norm();
  if (!(d <= radius + tol)) return std::nullopt;
  vec<D> n;
  if (d > 0.0) {
    n = v / d;
  } else {
    require(fallback_normal.norm() > 0.5,
            "particle centre coincides with a block vertex and no fallback normal was given");
    n = fallback_normal;
  }
  return feature_hit<D>{n, vertex, d - radius, {1.0, 0.0, 0.0}, feature_kind::point, 1};
}

/// Eqs. 3–5: the projection k of the centre p on edge ij must lie strictly between i and j
/// (V_ki · V_kj < 0, Eq. 4) and d = |V_ip · n| < R + tol (Eq. 3, here ≤ so that touching counts,
/// as for the other two kernels). Weights w_i = d_jk/d_ij, w_j = d_ik/d_ij (Eq. 5).
/// A centre exactly on the edge has no defined normal; `fallback_normal` (unit, e.g. the outward
/// normal of the block facet) is used then, else a direction perpendicular to the edge.
template <int D>
std::optional<feature_hit<D>> particle_edge(const vec<D>& centre, double radius, const vec<D>& a,
                                            const vec<D>& b, double tol = 0.0,
                                            const vec<D>& fallback_normal = vec<D>::Zero()) {
  detail::check_particle(radius, tol);
  const vec<D> ab = b - a;
  const double len2 = ab.squaredNorm();
  require(len2 > 0.0 && std::isfinite(len2), "degenerate block edge: zero length at (",
          a.transpose(), ")");
  const double t = (centre - a).dot(ab) / len2;  // k = a + t (b − a)
  // V_ki · V_kj < 0  ⇔  0 < t < 1 (k strictly inside the edge).
  if (!(t > 0.0 && t < 1.0)) return std::nullopt;
  const vec<D> k = a + t * ab;
  const vec<D> v = centre - k;
  const double d = v.norm();
  if (!(d <= radius + tol)) return std::nullopt;
  vec<D> n;
  if (d > 0.0) {
    n = v / d;
  } else if (fallback_normal.norm() > 0.5) {  // centre on the edge: the caller's outward side
    n = fallback_normal;
  } else {  // no outward side given: the in-plane (2D) or any perpendicular direction
    if constexpr (D == 2) {
      n = vec<D>(ab.y(), -ab.x()).normalized();
    } else {
      n = ab.unitOrthogonal();
    }
  }
  return feature_hit<D>{n, k, d - radius, {1.0 - t, t, 0.0}, feature_kind::edge, 2};
}

/// Eqs. 6–10 for a triangular face ijk (3D). In the face's local frame (e1 along ij, e3 the face
/// normal) the distance is d = x_p3 − x_i3 (Eq. 6), the projection m = (x_p1, x_p2, x_i3) (Eq. 8).
/// The inside test J_ijk = 1 (Eqs. 9–10) says that m sees the three vertices in the same turning
/// sense; it is evaluated as the equivalent, round-off-robust condition that the barycentric
/// coordinates of m are all positive, and those coordinates are the node weights.
/// The contact uses |d| (Eq. 7 with d taken unsigned): the normal points from m to the centre.
inline std::optional<feature_hit<3>> particle_face(const Eigen::Vector3d& centre, double radius,
                                                   const Eigen::Vector3d& a,
                                                   const Eigen::Vector3d& b,
                                                   const Eigen::Vector3d& c, double tol = 0.0) {
  detail::check_particle(radius, tol);
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const Eigen::Vector3d area2 = ab.cross(ac);
  const double a2 = area2.norm();
  require(a2 > 1e-14 * ab.squaredNorm() && std::isfinite(a2),
          "degenerate block face: zero area at (", a.transpose(), ")");
  // Local frame of the face (Fig. 2): e1 along ij, e3 the unit normal, e2 = e3 × e1.
  const Eigen::Vector3d e3 = area2 / a2;
  const Eigen::Vector3d e1 = ab.normalized();
  const Eigen::Vector3d e2 = e3.cross(e1);
  const Eigen::Vector3d pl = centre - a;  // local coordinates relative to vertex i
  const double d = pl.dot(e3);            // Eq. 6 (x_i3 = 0 in this frame)
  if (!(std::abs(d) <= radius + tol)) return std::nullopt;  // Eq. 7
  // Barycentric coordinates of m = (x_p1, x_p2, 0) in the 2D local frame.
  const double mx = pl.dot(e1), my = pl.dot(e2);
  const double bx = ab.dot(e1), cx = ac.dot(e1), cy = ac.dot(e2);  // by = 0 by construction
  const double det = bx * cy;
  const double wb = (mx * cy - my * cx) / det;
  const double wc = (bx * my) / det;
  const double wa = 1.0 - wb - wc;
  if (!(wa > 0.0 && wb > 0.0 && wc > 0.0)) return std::nullopt;  // Eq. 10
  const Eigen::Vector3d m = a + mx * e1 + my * e2;               // Eq. 8
  const Eigen::Vector3d n = d >= 0.0 ? e3 : Eigen::Vector3d(-e3);
  return feature_hit<3>{n, m, std::abs(d) - radius, {wa, wb, wc}, feature_kind::face, 3};
}

/// The closest feature of one block facet (an edge in 2D, a triangle in 3D) that the particle
/// touches: the facet interior, one of its edges or one of its vertices, each tested with the
/// paper's kernel for that feature. The Voronoi regions of the features are disjoint, so the
/// smallest distance among the kernels whose projection condition holds is the distance to the
/// facet, and that kernel's hit is returned. `outward` (unit, optional) is used only when the
/// centre lies exactly on a vertex or an edge, where no normal is defined.
template <int D>
std::optional<feature_hit<D>> particle_facet(const vec<D>& centre, double radius,
                                             const std::array<vec<D>, D>& corners, double tol = 0.0,
                                             const vec<D>& outward = vec<D>::Zero()) {
  std::optional<feature_hit<D>> best;
  auto keep = [&best](std::optional<feature_hit<D>> hit, std::array<int, 3> local) {
    if (hit && (!best || hit->gap < best->gap)) {
      hit->local = local;
      best = hit;
    }
  };
  if constexpr (D == 3) {
    keep(particle_face(centre, radius, corners[0], corners[1], corners[2], tol), {0, 1, 2});
    for (int e = 0; e < 3; ++e) {
      const int i = e, j = (e + 1) % 3;
      keep(particle_edge<3>(centre, radius, corners[i], corners[j], tol, outward), {i, j, 0});
    }
  } else {
    keep(particle_edge<2>(centre, radius, corners[0], corners[1], tol, outward), {0, 1, 0});
  }
  for (int v = 0; v < D; ++v)
    keep(particle_point<D>(centre, radius, corners[v], tol, outward), {v, 0, 0});
  return best;
}

/// A particle–particle contact: unit normal from particle a to particle b, the gap
/// (|x_b − x_a| − R_a − R_b; negative is overlap) and the contact point, taken in the middle of
/// the overlap region along the normal.
template <int D>
struct pair_hit {
  vec<D> normal;
  vec<D> point;
  double gap;
};

template <int D>
std::optional<pair_hit<D>> particle_particle(const vec<D>& xa, double ra, const vec<D>& xb,
                                             double rb, double tol = 0.0) {
  detail::check_particle(ra, tol);
  detail::check_particle(rb, tol);
  const vec<D> v = xb - xa;
  const double d = v.norm();
  if (!(d <= ra + rb + tol)) return std::nullopt;
  require(d > 0.0, "two particles have coincident centres at (", xa.transpose(), ")");
  const vec<D> n = v / d;
  const double gap = d - ra - rb;
  return pair_hit<D>{n, (xa + (ra + 0.5 * gap) * n).eval(), gap};
}

}  // namespace bpcm
