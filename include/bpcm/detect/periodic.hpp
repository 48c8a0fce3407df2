#pragma once
/// \file
/// Periodic boundaries for particles, along any subset of the axes (2D and 3D), as in the
/// standard chute benchmark (periodic in x and y, LAMMPS `boundary p p fs`).
///
/// Detection works on images: every particle within reach of a periodic face gets a ghost copy
/// shifted by ±L along that axis (copies of copies give the edge and corner images), and any
/// broad phase runs unchanged on particles plus ghosts. A candidate (real i, ghost of j) becomes
/// the pair (min, max) of the two real particles with the image offset `shift` of the second:
/// the second's centre is taken at x_b + shift. Ghost–ghost candidates are dropped (their real
/// counterparts are found too), and the two mirror candidates (i, ghost j), (ghost i, j) give
/// the same (a, b, shift) and are merged. A box shorter than two interaction reaches along a
/// periodic axis would let a particle meet two images of the same neighbour; it is rejected.

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

/// The periodic cell: [lo, hi) along every axis k with periodic[k]; other axes are open.
template <int D>
struct periodic_box {
  vec<D> lo = vec<D>::Zero();
  vec<D> hi = vec<D>::Zero();
  std::array<bool, D> periodic{};

  bool any() const {
    return std::any_of(periodic.begin(), periodic.end(), [](bool p) { return p; });
  }
  double length(int k) const { return hi[k] - lo[k]; }

  /// Makes axis k periodic over [lo, hi).
  void set_axis(int k, double lo_k, double hi_k) {
    require(k >= 0 && k < D, "periodic_box: axis ", k, " does not exist in ", D, "D");
    require(std::isfinite(lo_k) && std::isfinite(hi_k) && hi_k > lo_k, "periodic_box: axis ", k,
            " needs lo < hi, got ", lo_k, " and ", hi_k);
    lo[k] = lo_k;
    hi[k] = hi_k;
    periodic[k] = true;
  }

  /// Brings x back into the cell along the periodic axes.
  void wrap(vec<D>& x) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic[k]) continue;
      const double l = length(k);
      if (x[k] < lo[k] || x[k] >= hi[k]) {
        x[k] -= l * std::floor((x[k] - lo[k]) / l);
        if (x[k] >= hi[k]) x[k] -= l;  // rounding of a value just below lo
      }
    }
  }
};

/// A particle pair a < b whose second centre is taken at x_b + shift.
template <int D>
struct periodic_pair {
  index a;
  index b;
  vec<D> shift;
};

/// Builds the ghost images and maps broad-phase candidates back to real particles.
template <int D>
class periodic_images {
 public:
  /// Centres and radii of the real particles followed by their ghosts (for the broad phase).
  const std::vector<vec<D>>& centres() const { return x_; }
  const std::vector<double>& radii() const { return r_; }

  /// Ghosts of every particle within `reach` of a periodic face (reach ≥ the largest centre
  /// distance at which two particles can be candidates: 2 (R_max + margin)).
  void build(const periodic_box<D>& box, span_of<vec<D>> x, span_of<double> r, double reach) {
    n_ = x.size();
    x_.assign(x.begin(), x.end());
    r_.assign(r.begin(), r.end());
    origin_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) origin_[i] = static_cast<index>(i);
    shift_.assign(n_, vec<D>::Zero());
    for (int k = 0; k < D; ++k) {
      if (!box.periodic[k]) continue;
      const double l = box.length(k);
      require(l > 2.0 * reach, "periodic_box: axis ", k, " length ", l,
              " is not longer than twice the interaction reach ", reach);
      const std::size_t count = x_.size();  // images of earlier axes get images too (corners)
      for (std::size_t g = 0; g < count; ++g) {
        for (const double s : {l, -l}) {
          const bool near = s > 0 ? x_[g][k] < box.lo[k] + reach : x_[g][k] >= box.hi[k] - reach;
          if (!near) continue;
          vec<D> y = x_[g];
          y[k] += s;
          vec<D> sh = shift_[g];
          sh[k] += s;
          x_.push_back(y);
          r_.push_back(r_[g]);
          origin_.push_back(origin_[g]);
          shift_.push_back(sh);
        }
      }
    }
  }

  /// Real pairs (a < b, with b's image offset) of the candidates over real + ghost particles,
  /// sorted by (a, b) without duplicates; `keep(a, b)` filters them (e.g. frozen pairs).
  template <class Keep>
  void map(const std::vector<std::pair<index, index>>& candidates,
           std::vector<periodic_pair<D>>& out, Keep&& keep) const {
    out.clear();
    const auto n = static_cast<index>(n_);
    for (const auto& [i, j] : candidates) {
      if (i >= n && j >= n) continue;
      index a = origin_[static_cast<std::size_t>(i)], b = origin_[static_cast<std::size_t>(j)];
      vec<D> s = shift_[static_cast<std::size_t>(j)] - shift_[static_cast<std::size_t>(i)];
      require(a != b, "periodic_box: particle ", a, " meets its own image");
      if (a > b) std::swap(a, b), s = -s;
      if (keep(a, b)) out.push_back({a, b, s});
    }
    const auto less = [](const periodic_pair<D>& p, const periodic_pair<D>& q) {
      if (p.a != q.a) return p.a < q.a;
      if (p.b != q.b) return p.b < q.b;
      return std::lexicographical_compare(p.shift.data(), p.shift.data() + D, q.shift.data(),
                                          q.shift.data() + D);
    };
    if (!std::is_sorted(out.begin(), out.end(), less)) std::sort(out.begin(), out.end(), less);
    out.erase(std::unique(out.begin(), out.end(),
                          [](const periodic_pair<D>& p, const periodic_pair<D>& q) {
                            return p.a == q.a && p.b == q.b && p.shift == q.shift;
                          }),
              out.end());
    for (std::size_t c = 1; c < out.size(); ++c)
      require(out[c - 1].a != out[c].a || out[c - 1].b != out[c].b, "periodic_box: particles ",
              out[c].a, " and ", out[c].b, " are candidates through two different images");
  }

 private:
  std::size_t n_ = 0;
  std::vector<vec<D>> x_;
  std::vector<double> r_;
  std::vector<index> origin_;
  std::vector<vec<D>> shift_;
};

}  // namespace bpcm
