#pragma once
/// \file
/// Dense random packings: fill a region (box, polygon with holes, closed triangle surface) with a
/// target number of particles of a uniform radius distribution at a chosen porosity, seeded and
/// reproducible.
///
/// Method: radii are drawn first and scaled so that the solid measure is (1 − n)·V for the target
/// porosity n; centres are drawn uniformly inside the region; then overlaps are relaxed by
/// repeated, symmetric pair separation (each particle of an overlapping pair moves half the
/// overlap along the pair normal) and pushes back from the boundary, until the largest overlap is
/// below `overlap_tolerance` × mean radius. Updates are gathered per particle in a fixed pair
/// order (Jacobi sweeps), so the result does not depend on threads or hashing. Random close
/// packing bounds what is reachable: about n ≈ 0.16–0.18 for discs and 0.36–0.38 for spheres
/// (monodisperse; a wider size range packs denser). A porosity below what the particles can reach
/// ends with an error that says so.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

struct packing_params {
  index count = 1000;               ///< number of particles
  double porosity = 0.25;           ///< target void fraction of the region
  double radius_cov = 0.3;          ///< coefficient of variation of the uniform radius distribution
  std::uint64_t seed = 1;           ///< random seed (std::mt19937_64)
  double overlap_tolerance = 1e-3;  ///< stop when every overlap < tolerance × mean radius
  int max_sweeps = 20000;           ///< relaxation sweeps before giving up
  /// Verlet skin of the neighbour search, in mean radii (0: a search every sweep). The result
  /// does not depend on it; only the number of searches does.
  double skin = 0.1;
};

template <int D>
struct packing {
  std::vector<vec<D>> centres;
  std::vector<double> radii;
  double porosity = 0.0;     ///< 1 − Σ particle measure / region measure
  double max_overlap = 0.0;  ///< largest remaining overlap / mean radius
  int sweeps = 0;            ///< relaxation sweeps used
  int searches = 0;          ///< neighbour searches of those sweeps (fewer with a skin)
  double mean_radius = 0.0;

  /// Pairs whose gap is at most `gap_tolerance` × mean radius: the contacts a bonded packing
  /// starts with.
  template <class Broad>
  std::vector<std::pair<index, index>> touching_pairs(Broad& broad, double gap_tolerance) const {
    candidate_pairs<D> c;
    const double margin = 0.5 * gap_tolerance * mean_radius;
    broad.template find<D>(centres, radii, std::span<const aabb<D>>{}, margin, c);
    std::vector<std::pair<index, index>> out;
    for (const auto& [i, j] : c.particle_particle)
      if ((centres[j] - centres[i]).norm() - radii[i] - radii[j] <= gap_tolerance * mean_radius)
        out.emplace_back(i, j);
    return out;
  }
  /// Mean number of touching neighbours per particle.
  template <class Broad>
  double coordination(Broad& broad, double gap_tolerance) const {
    return centres.empty()
               ? 0.0
               : 2.0 * static_cast<double>(touching_pairs(broad, gap_tolerance).size()) /
                     static_cast<double>(centres.size());
  }
};

/// Fills `region` (box_region, polygon_region or surface_region of geometry/region.hpp) using
/// the broad phase `broad` for neighbour search (pocm for large counts, brute_force for tests).
/// A user region answers bounds(), measure() and distance(x) as those do; its signed distance
/// must change by no more than x moves (1-Lipschitz, as a true distance or the box's
/// nearest-wall bound is), which the relaxation relies on to skip particles far inside.
template <int D, class Region, class Broad>
packing<D> pack_region(const Region& region, const packing_params& p, Broad broad) {
  require(p.count > 0, "packing: the particle count must be positive, got ", p.count);
  require(p.porosity > 0.0 && p.porosity < 1.0, "packing: porosity must lie in (0, 1), got ",
          p.porosity);
  require(p.radius_cov >= 0.0 && p.radius_cov < 1.0 / std::sqrt(3.0),
          "packing: the radius coefficient of variation must lie in [0, 0.577), got ",
          p.radius_cov);
  const double volume = region.measure();
  require(volume > 0.0, "packing: the region has no volume (", volume, ")");
  require(std::isfinite(p.skin) && p.skin >= 0.0, "packing: the skin must be >= 0 mean radii, got ",
          p.skin);

  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Uniform radii with mean 1 and the requested coefficient of variation, then scaled so the
  // solid fills (1 − n) of the region.
  const double half_width = std::sqrt(3.0) * p.radius_cov;
  packing<D> out;
  out.radii.resize(p.count);
  double solid = 0.0;
  for (auto& r : out.radii) {
    r = 1.0 - half_width + 2.0 * half_width * unit(rng);
    solid += dimension<D>::ball_volume(r);
  }
  const double scale = std::pow((1.0 - p.porosity) * volume / solid, 1.0 / D);
  double sum_r = 0.0;
  for (auto& r : out.radii) sum_r += (r *= scale);
  out.mean_radius = sum_r / p.count;
  // Larger particles first: they are the hardest to place.
  std::sort(out.radii.begin(), out.radii.end(), std::greater<>());

  const aabb<D> box = region.bounds();
  out.centres.resize(p.count);
  for (index i = 0; i < p.count; ++i) {
    int attempts = 0;
    for (;; ++attempts) {
      require(attempts < 100000, "packing: particle ", i, " of radius ", out.radii[i],
              " finds no place inside the region");
      vec<D> x;
      for (int k = 0; k < D; ++k) x[k] = box.lo[k] + (box.hi[k] - box.lo[k]) * unit(rng);
      if (region.distance(x).distance <= -out.radii[i]) {
        out.centres[i] = x;
        break;
      }
    }
  }

  candidate_pairs<D> pairs;
  std::vector<vec<D>> shift(p.count);
  const double tolerance = p.overlap_tolerance * out.mean_radius;
  // Boundary pushes without a distance evaluation per particle and sweep: the signed distance
  // of every region is 1-Lipschitz (it changes by at most the distance the centre moved), so
  // `reach[i]` — the excess d + r at the last evaluation plus the path moved since — bounds the
  // excess now. A particle whose bound is below zero by more than a round-off margin cannot
  // touch the boundary and is skipped; every other one is evaluated exactly as before, so the
  // packing is the same, bit for bit, only faster (most particles are far from the boundary).
  std::vector<double> reach(p.count, std::numeric_limits<double>::infinity());
  const double clear_margin = 1e-6 * out.mean_radius;
  // Candidate pairs with a skin: the broad phase is asked for pairs within 2·skin and its list
  // serves until some centre has moved more than `skin` from where it was at that search (a
  // pair that overlaps now was then closer than 2·skin). The list is sorted by (i, j), as a
  // fresh search's is, and pairs not in overlap add nothing, so the sweeps see the same
  // overlapping pairs in the same order as with a search every sweep.
  const double skin = p.skin * out.mean_radius;
  std::vector<vec<D>> searched_at;
  for (out.sweeps = 0; out.sweeps < p.max_sweeps; ++out.sweeps) {
    bool stale = searched_at.empty() || skin == 0.0;
    for (index i = 0; i < p.count && !stale; ++i)
      stale = (out.centres[i] - searched_at[i]).squaredNorm() > skin * skin;
    if (stale) {
      broad.template find<D>(out.centres, out.radii, std::span<const aabb<D>>{}, skin, pairs);
      searched_at = out.centres;
      ++out.searches;
    }
    for (auto& s : shift) s.setZero();
    double worst = 0.0;
    for (const auto& [i, j] : pairs.particle_particle) {
      const vec<D> d = out.centres[j] - out.centres[i];
      const double dist = d.norm();
      const double overlap = out.radii[i] + out.radii[j] - dist;
      if (overlap <= 0.0) continue;
      worst = std::max(worst, overlap);
      // Coincident centres: separate along a fixed axis (deterministic).
      const vec<D> n = dist > 0.0 ? vec<D>(d / dist) : vec<D>(vec<D>::Unit(0));
      shift[i] -= 0.5 * overlap * n;
      shift[j] += 0.5 * overlap * n;
    }
    for (index i = 0; i < p.count; ++i) {
      if (reach[i] < -clear_margin) continue;
      const auto b = region.distance(out.centres[i]);
      const double excess = b.distance + out.radii[i];
      reach[i] = excess;
      if (excess > 0.0) {
        worst = std::max(worst, excess);
        shift[i] -= excess * b.outward;
      }
    }
    if (worst < tolerance) break;
    for (index i = 0; i < p.count; ++i) {
      out.centres[i] += shift[i];
      reach[i] += shift[i].norm();
    }
  }
  // Final measurement of what remains.
  broad.template find<D>(out.centres, out.radii, std::span<const aabb<D>>{}, 0.0, pairs);
  double worst = 0.0;
  for (const auto& [i, j] : pairs.particle_particle)
    worst = std::max(worst, out.radii[i] + out.radii[j] - (out.centres[j] - out.centres[i]).norm());
  for (index i = 0; i < p.count; ++i)
    worst = std::max(worst, region.distance(out.centres[i]).distance + out.radii[i]);
  out.max_overlap = worst / out.mean_radius;
  require(out.max_overlap < 10.0 * p.overlap_tolerance, "packing: after ", out.sweeps,
          " sweeps the largest overlap is still ", out.max_overlap, " mean radii; porosity ",
          p.porosity, " is probably below what ", p.count,
          " particles of this size range can reach");
  double filled = 0.0;
  for (double r : out.radii) filled += dimension<D>::ball_volume(r);
  out.porosity = 1.0 - filled / volume;
  return out;
}

}  // namespace bpcm
