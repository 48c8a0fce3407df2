#pragma once
/// \file
/// Geometry of the CDEM semi-spring & semi-edge contact model between blocks (Feng et al. 2014,
/// the seed paper's ref. [14]; docs/theory.md §5).
///
/// A *semi-spring* is a block vertex indented slightly into one of its free facets: the point
/// x = v + η (c − v), with c the facet centroid and η the indentation. Each free facet owns one
/// semi-spring per vertex (2 per edge in 2D, 3 per triangle in 3D) with a tributary area of the
/// facet measure divided by its vertex count. A semi-spring of a *mother* facet touches a *son*
/// (target) facet when its projection on the target lies strictly inside it; the normal is the
/// target's outward normal and the gap the signed distance to the target plane. Because the point
/// is indented, a vertex meeting a corner or an edge end still has exactly one target, which is
/// what removes the vertex–vertex ambiguity of classical block contact.
///
/// A *semi-edge* (3D only) is an edge of a mother facet indented into that facet the same way;
/// it touches a son facet's edge when the closest points of the two segments lie inside both.
/// It catches edge-to-edge crossings that no semi-spring sees, between facets that meet at an
/// angle (semi_edge_flat_cosine).
///
/// Mother and son. Each facet is the mother of its own semi-springs against every other facet it
/// may touch, so an interface is seen from both sides. Seen from one side only, a block narrower
/// than the facets under it could sit between two rows of springs and sink through; from both
/// sides, the finer of the two discretisations always supports the contact. The two sides are two
/// quadratures of the same interface, so each spring carries its vertex's tributary area times
/// a share: the son's size squared over the sum of both sizes squared (`interface_share`), the
/// weight of a quadrature whose error goes as h². Matched meshes share half and half; a fine
/// block on a coarse bed puts 16/17 of the area on its own springs at a size ratio of 4, so the
/// interface keeps its area (and its bonded strength) even where the bed's springs lie outside
/// the block. The shares of both sides add up to one wherever both cover the interface. Facets
/// of one cell never touch, nor do facets of one body that share a node: material still joins
/// them (`may_touch`).

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/mesh.hpp"
#include "bpcm/core/types.hpp"

namespace bpcm {

/// One semi-spring: the facet it belongs to, its position as weights on the facet's nodes (so its
/// velocity and the reaction on the mother follow the facet's shape functions), and its area.
template <int D>
struct semi_spring {
  index facet;
  std::array<double, D> weights;
  double area;
};

/// Measure (length in 2D, area in 3D) of a facet.
template <int D>
double facet_measure(const std::vector<vec<D>>& x, const facet<D>& f) {
  if constexpr (D == 2) {
    return (x[f.nodes[1]] - x[f.nodes[0]]).norm();
  } else {
    return 0.5 * (x[f.nodes[1]] - x[f.nodes[0]]).cross(x[f.nodes[2]] - x[f.nodes[0]]).norm();
  }
}

/// The semi-springs of all facets, vertex by vertex, indented by `indent` ∈ (0, 0.5).
template <int D>
std::vector<semi_spring<D>> make_semi_springs(const std::vector<vec<D>>& x,
                                              const std::vector<facet<D>>& facets, double indent) {
  require(indent > 0.0 && indent < 0.5, "semi-spring indentation must lie in (0, 0.5), got ",
          indent);
  std::vector<semi_spring<D>> springs;
  springs.reserve(facets.size() * D);
  for (index f = 0; f < static_cast<index>(facets.size()); ++f) {
    const double area = facet_measure<D>(x, facets[f]);
    require(area > 0.0, "facet ", f, " of cell ", facets[f].cell, " is degenerate (measure ", area,
            ")");
    for (int v = 0; v < D; ++v) {
      // x = v + η (c − v) with c = Σ x_k / D: weight (1 − η) + η/D on v, η/D on the others.
      // Half the tributary area: the share of matched meshes (interface_share scales it).
      semi_spring<D> s{f, {}, area / (2 * D)};
      s.weights.fill(indent / D);
      s.weights[v] += 1.0 - indent;
      springs.push_back(s);
    }
  }
  return springs;
}

/// The size h of a facet: its length in 2D, the square root of its area in 3D.
template <int D>
double facet_size(const std::vector<vec<D>>& x, const facet<D>& f) {
  const double m = facet_measure<D>(x, f);
  return D == 2 ? m : std::sqrt(m);
}

/// Share of its tributary area that a spring of `mother` carries against `son` (file comment):
/// h_son²/(h_mother² + h_son²), ½ for facets of one size.
template <int D>
double interface_share(const std::vector<vec<D>>& x, const facet<D>& mother, const facet<D>& son) {
  const double hm = facet_size<D>(x, mother), hs = facet_size<D>(x, son);
  return hs * hs / (hm * hm + hs * hs);
}

/// Position of a point given by weights on a facet's nodes.
template <int D>
vec<D> facet_point(const std::vector<vec<D>>& x, const facet<D>& f,
                   const std::array<double, D>& w) {
  vec<D> p = vec<D>::Zero();
  for (int k = 0; k < D; ++k) p += w[k] * x[f.nodes[k]];
  return p;
}

/// A semi-spring (or semi-edge) touching a target facet: normal (target outward, pointing from
/// the son towards the mother), signed gap (negative is penetration), the target point, and the
/// weights of both points on their facets' nodes.
template <int D>
struct block_hit {
  vec<D> normal;
  double gap;
  vec<D> target_point;
  std::array<double, D> mother_weights;
  std::array<double, D> target_weights;
};

/// Semi-spring at `p` against a target facet with corners `t` and outward normal `n`: the
/// projection must lie strictly inside the target, and the gap must lie in [−max_penetration,
/// tol].
template <int D>
std::optional<block_hit<D>> semi_spring_target(const vec<D>& p, const std::array<vec<D>, D>& t,
                                               const vec<D>& n, double tol,
                                               double max_penetration) {
  const double gap = (p - t[0]).dot(n);
  if (gap > tol || gap < -max_penetration) return std::nullopt;
  const vec<D> q = p - gap * n;  // projection on the target plane
  std::array<double, D> w{};
  if constexpr (D == 2) {
    const vec<D> e = t[1] - t[0];
    const double s = (q - t[0]).dot(e) / e.squaredNorm();
    if (!(s > 0.0 && s < 1.0)) return std::nullopt;
    w = {1.0 - s, s};
  } else {
    const vec<D> e1 = t[1] - t[0], e2 = t[2] - t[0], r = q - t[0];
    const double a = e1.dot(e1), b = e1.dot(e2), c = e2.dot(e2), d = r.dot(e1), e = r.dot(e2);
    const double det = a * c - b * b;
    const double w1 = (c * d - b * e) / det, w2 = (a * e - b * d) / det;
    w = {1.0 - w1 - w2, w1, w2};
    if (!(w[0] > 0.0 && w[1] > 0.0 && w[2] > 0.0)) return std::nullopt;
  }
  return block_hit<D>{n, gap, q, {}, w};
}

/// Semi-edge (p0, p1) against a target edge (t0, t1) in 3D. The normal is along the cross product
/// of the edge directions, oriented along `son_outward` (the target facet's outward normal) so it
/// points from the son towards the mother; the gap is the signed distance between the two lines
/// at their closest points, which must lie strictly inside both segments. Near-parallel edges
/// (|sin| < 1e-6) are left to the semi-springs.
inline std::optional<block_hit<3>> semi_edge_target(const Eigen::Vector3d& p0,
                                                    const Eigen::Vector3d& p1,
                                                    const Eigen::Vector3d& t0,
                                                    const Eigen::Vector3d& t1,
                                                    const Eigen::Vector3d& son_outward, double tol,
                                                    double max_penetration) {
  const Eigen::Vector3d u = p1 - p0, v = t1 - t0;
  Eigen::Vector3d n = u.cross(v);
  const double nn = n.norm();
  if (nn < 1e-6 * u.norm() * v.norm()) return std::nullopt;
  n /= nn;
  if (n.dot(son_outward) < 0.0) n = -n;
  // Closest points p0 + s u and t0 + r v.
  const Eigen::Vector3d w0 = p0 - t0;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w0), e = v.dot(w0);
  const double den = a * c - b * b;
  const double s = (b * e - c * d) / den, r = (a * e - b * d) / den;
  if (!(s > 0.0 && s < 1.0 && r > 0.0 && r < 1.0)) return std::nullopt;
  const Eigen::Vector3d target = t0 + r * v;
  const double gap = (p0 + s * u - target).dot(n);
  if (gap > tol || gap < -max_penetration) return std::nullopt;
  return block_hit<3>{n, gap, target, {1.0 - s, s, 0.0}, {1.0 - r, r, 0.0}};
}

/// False for facet pairs that must not touch: the same cell, or the same body sharing a node.
template <int D>
bool may_touch(const facet<D>& mother, int mother_body, const facet<D>& son, int son_body) {
  if (mother.cell == son.cell) return false;
  if (mother_body == son_body)
    for (index a : mother.nodes)
      for (index b : son.nodes)
        if (a == b) return false;
  return true;
}

}  // namespace bpcm

namespace bpcm {

/// A block–block contact found by a semi-spring (`spring` ≥ 0) or, in 3D, a semi-edge.
template <int D>
struct block_contact {
  index mother_facet;
  index son_facet;
  index spring;  ///< the semi-spring, or no_index for a semi-edge contact
  double area;   ///< tributary area carried by the contact
  block_hit<D> hit;
};

/// Mother and son facets touch only when they face each other: their outward normals make an
/// angle above 120° (cosine below −½). A spring near a block corner would otherwise "touch" the
/// side facet next to it, whose normal is perpendicular.
inline constexpr double facing_cosine = 0.5;

/// Semi-edges form only between facets that meet at an angle: where the outward normals are
/// within 10° of opposite (cosine below −cos 10°) the facets lie face to face, and the
/// semi-springs of both sides carry the contact. Between coplanar facets the semi-edges were
/// edges crossing in the contact plane; sliding past each other they appeared and vanished every
/// few steps, each with the force K × overlap, and pumped energy into a block sliding on a
/// finely meshed bed (undamped, 30° and φ = 20°: s +1.3 % on 64 bed cells, +2.1 % on 16, against
/// within 0.03 % without them; docs/coupling.md §2).
inline const double semi_edge_flat_cosine = std::cos(10.0 * std::numbers::pi / 180.0);

/// All semi-spring contacts among candidate (spring, facet) pairs, in candidate order. `body`
/// gives each cell's body id; `max_penetration` bounds the accepted overlap (deeper is taken as
/// the far side of a thin body, not a contact). Mother and son facets must face each other
/// (facing_cosine).
template <int D>
void semi_spring_contacts(const std::vector<vec<D>>& x, const std::vector<facet<D>>& facets,
                          const std::vector<int>& body, const std::vector<semi_spring<D>>& springs,
                          const std::vector<std::pair<index, index>>& candidates, double tol,
                          double max_penetration, std::vector<block_contact<D>>& out) {
  out.clear();
  for (const auto& [s, f] : candidates) {
    const semi_spring<D>& spring = springs[s];
    const facet<D>& mother = facets[spring.facet];
    const facet<D>& son = facets[f];
    if (!may_touch<D>(mother, body[mother.cell], son, body[son.cell])) continue;
    const vec<D> n_son = facet_normal<D>(x, son);
    if (facet_normal<D>(x, mother).dot(n_son) > -facing_cosine) continue;
    std::array<vec<D>, D> corners;
    for (int k = 0; k < D; ++k) corners[k] = x[son.nodes[k]];
    auto hit = semi_spring_target<D>(facet_point<D>(x, mother, spring.weights), corners, n_son, tol,
                                     max_penetration);
    if (!hit) continue;
    hit->mother_weights = spring.weights;
    // spring.area is half the tributary area (the matched-mesh share)
    out.push_back(
        {spring.facet, f, s, 2.0 * spring.area * interface_share<D>(x, mother, son), *hit});
  }
}

/// Semi-edge contacts (3D) among candidate (mother facet, son facet) pairs: each edge of the
/// mother facet, indented by `indent` towards its centroid, against each edge of the son facet.
/// The contact carries the area of one semi-spring of the mother facet against this son (a
/// third of the mother's area times interface_share).
inline void semi_edge_contacts(const std::vector<Eigen::Vector3d>& x,
                               const std::vector<facet<3>>& facets, const std::vector<int>& body,
                               const std::vector<std::pair<index, index>>& facet_pairs,
                               double indent, double tol, double max_penetration,
                               std::vector<block_contact<3>>& out) {
  for (const auto& [fm, fs] : facet_pairs) {
    const facet<3>& mother = facets[fm];
    const facet<3>& son = facets[fs];
    if (!may_touch<3>(mother, body[mother.cell], son, body[son.cell])) continue;
    const Eigen::Vector3d n_son = facet_normal<3>(x, son);
    const double facing = facet_normal<3>(x, mother).dot(n_son);
    if (facing > -facing_cosine || facing < -semi_edge_flat_cosine) continue;
    for (int e = 0; e < 3; ++e) {
      // Indented edge endpoints as weights on the mother facet's three nodes.
      std::array<std::array<double, 3>, 2> ends;
      for (int k = 0; k < 2; ++k) {
        ends[k].fill(indent / 3.0);
        ends[k][(e + k) % 3] += 1.0 - indent;
      }
      const Eigen::Vector3d p0 = facet_point<3>(x, mother, ends[0]);
      const Eigen::Vector3d p1 = facet_point<3>(x, mother, ends[1]);
      for (int g = 0; g < 3; ++g) {
        const int a = g, b = (g + 1) % 3;
        auto hit =
            semi_edge_target(p0, p1, x[son.nodes[a]], x[son.nodes[b]], n_son, tol, max_penetration);
        if (!hit) continue;
        const double s = hit->mother_weights[1], r = hit->target_weights[1];
        for (int k = 0; k < 3; ++k)
          hit->mother_weights[k] = (1.0 - s) * ends[0][k] + s * ends[1][k];
        hit->target_weights = {0.0, 0.0, 0.0};
        hit->target_weights[a] = 1.0 - r;
        hit->target_weights[b] = r;
        out.push_back({fm, fs, no_index,
                       facet_measure<3>(x, mother) / 3.0 * interface_share<3>(x, mother, son),
                       *hit});
      }
    }
  }
}

}  // namespace bpcm
