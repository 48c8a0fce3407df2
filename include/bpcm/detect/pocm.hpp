#pragma once
/// \file
/// Particle-oriented cell mapping (POCM), the broad phase of the paper's §2: the boxes of
/// particles and block facets are mapped to the cells of a uniform background grid; each particle
/// is a master that checks the objects in the cells its own box covers.
///
/// Layout: one pass computes the boxes and the grid; a counting sort over cell buckets gives two
/// compressed (CSR) lists, particles per bucket and facets per bucket, so there is no per-cell
/// allocation and no map. When the grid of the particle region has at most a few cells per box
/// entry it is stored densely (bucket = linear cell number); otherwise cells are hashed into a
/// table of about twice the number of entries, so that empty cells cost nothing however far apart
/// the particles are. Facet boxes are clipped to the particle region first: a cell no particle
/// covers is never queried.
///
/// Each pair is reported once: only from the cell that holds the lower corner of the two boxes'
/// intersection (a cell both boxes cover). Together with i < j this needs no duplicate removal,
/// and hashing collisions only add box tests, never pairs. The work is linear in the number of
/// objects for a bounded radius ratio.
///
/// Cell size: by default the mean particle box width 2 (r̄ + margin), but at least an eighth of
/// the widest box, so that the largest particle covers at most 9^D cells. Cost per particle is
/// (cells it covers) × (entries per cell); with widths spread 1:10 a cell sized from the largest
/// particle would hold hundreds of small ones in 3D (docs/performance.md measures both choices).

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/brute_force.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

class pocm {
 public:
  /// `cell_size` > 0 fixes the cell edge length; 0 chooses it from the radii at every call.
  explicit pocm(double cell_size = 0.0) : fixed_cell_(cell_size) {
    require(std::isfinite(cell_size) && cell_size >= 0.0, "pocm: cell size must be >= 0, got ",
            cell_size);
  }

  /// What the last find() used (for benchmarks and tests).
  struct statistics {
    double cell_size = 0.0;
    bool hashed = false;
    std::size_t buckets = 0;
    std::size_t particle_entries = 0;
    std::size_t facet_entries = 0;
  };
  const statistics& last() const { return stats_; }

  template <int D>
  void find(span_of<vec<D>> centres, span_of<double> radii, span_of<aabb<D>> facet_boxes,
            double margin, candidate_pairs<D>& out) {
    detail::check_broad_phase_input<D>(centres, radii, margin);
    out.clear();
    const std::size_t n = centres.size();
    stats_ = {};
    if (n == 0) return;

    // Particle boxes as lo/hi rows, and the particle region.
    pbox_.resize(2 * D * n);
    std::array<double, D> region_lo, region_hi;
    region_lo.fill(std::numeric_limits<double>::infinity());
    region_hi.fill(-std::numeric_limits<double>::infinity());
    double sum_width = 0.0, max_width = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const aabb<D> b = particle_box<D>(centres[i], radii[i], margin);
      double* row = &pbox_[2 * D * i];
      for (int k = 0; k < D; ++k) {
        row[k] = b.lo[k];
        row[D + k] = b.hi[k];
        region_lo[k] = std::min(region_lo[k], b.lo[k]);
        region_hi[k] = std::max(region_hi[k], b.hi[k]);
      }
      const double w = 2.0 * (radii[i] + margin);
      sum_width += w;
      max_width = std::max(max_width, w);
    }
    const double h = fixed_cell_ > 0.0
                         ? fixed_cell_
                         : std::max(sum_width / static_cast<double>(n), max_width / 8.0);
    inv_h_ = 1.0 / h;
    for (int k = 0; k < D; ++k) origin_[k] = region_lo[k];

    // Facet boxes clipped to the particle region; facets outside it can touch no particle.
    const std::size_t m = facet_boxes.size();
    fbox_.resize(2 * D * m);
    fkeep_.assign(m, 0);
    for (std::size_t f = 0; f < m; ++f) {
      const aabb<D>& b = facet_boxes[f];
      require(b.lo.allFinite() && b.hi.allFinite(), "pocm: facet ", f, " has a non-finite box");
      double* row = &fbox_[2 * D * f];
      bool inside = true;
      for (int k = 0; k < D; ++k) {
        row[k] = std::max(b.lo[k], region_lo[k]);
        row[D + k] = std::min(b.hi[k], region_hi[k]);
        inside = inside && row[k] <= row[D + k];
      }
      fkeep_[f] = inside;
    }

    // Grid extent in cells, entry counts, and the bucket layout (dense or hashed).
    std::array<std::int64_t, D> cells_per_axis;
    double dense_cells = 1.0;
    for (int k = 0; k < D; ++k) {
      const double c = std::floor((region_hi[k] - region_lo[k]) * inv_h_) + 1.0;
      require(c < 4.0e18, "pocm: the particle region spans too many cells (", c, ") along axis ", k,
              " for cell size ", h);
      cells_per_axis[k] = static_cast<std::int64_t>(c);
      dense_cells *= c;
    }
    std::size_t entries = 0;
    for (std::size_t i = 0; i < n; ++i) entries += cell_count<D>(&pbox_[2 * D * i]);
    std::size_t fentries = 0;
    for (std::size_t f = 0; f < m; ++f)
      if (fkeep_[f]) fentries += cell_count<D>(&fbox_[2 * D * f]);
    const double total = static_cast<double>(entries + fentries);
    hashed_ = dense_cells > 4.0 * total + 1024.0;
    std::size_t buckets;
    if (hashed_) {
      buckets = std::bit_ceil(static_cast<std::size_t>(2.0 * total) + 16);
      mask_ = buckets - 1;
    } else {
      buckets = static_cast<std::size_t>(dense_cells);
      stride_[0] = 1;
      for (int k = 1; k < D; ++k) stride_[k] = stride_[k - 1] * cells_per_axis[k - 1];
    }
    stats_ = {h, hashed_, buckets, entries, fentries};

    build<D>(pbox_, n, nullptr, buckets, entries, poffset_, pentry_);
    build<D>(fbox_, m, &fkeep_, buckets, fentries, foffset_, fentry_);

    // Each particle as master: the cells its box covers, the objects mapped to them.
    for (std::size_t ii = 0; ii < n; ++ii) {
      const index i = static_cast<index>(ii);
      const double* bi = &pbox_[2 * D * ii];
      const std::size_t pp_begin = out.particle_particle.size();
      const std::size_t pf_begin = out.particle_facet.size();
      for_each_cell<D>(bi, [&](const std::array<std::int64_t, D>& c, std::size_t bucket) {
        for (index e = poffset_[bucket]; e < poffset_[bucket + 1]; ++e) {
          const index j = pentry_[e];
          if (j <= i) continue;
          const double* bj = &pbox_[2 * D * static_cast<std::size_t>(j)];
          if (overlap<D>(bi, bj) && owns<D>(c, bi, bj)) out.particle_particle.emplace_back(i, j);
        }
        for (index e = foffset_[bucket]; e < foffset_[bucket + 1]; ++e) {
          const index f = fentry_[e];
          const aabb<D>& bf = facet_boxes[static_cast<std::size_t>(f)];
          // The exact test uses the unclipped facet box (same predicate as brute_force); the
          // owning cell lies in the particle box, hence in the clipped facet box as well.
          if (overlap_box<D>(bi, bf) && owns_box<D>(c, bi, bf))
            out.particle_facet.emplace_back(i, f);
        }
      });
      std::sort(out.particle_particle.begin() + static_cast<std::ptrdiff_t>(pp_begin),
                out.particle_particle.end());
      std::sort(out.particle_facet.begin() + static_cast<std::ptrdiff_t>(pf_begin),
                out.particle_facet.end());
    }
  }

 private:
  std::int64_t cell_of(double x, int k) const {
    return static_cast<std::int64_t>((x - origin_[k]) * inv_h_);  // x ≥ origin: truncation = floor
  }

  template <int D>
  std::size_t cell_count(const double* row) const {
    std::size_t c = 1;
    for (int k = 0; k < D; ++k)
      c *= static_cast<std::size_t>(cell_of(row[D + k], k) - cell_of(row[k], k) + 1);
    return c;
  }

  template <int D>
  std::size_t bucket_of(const std::array<std::int64_t, D>& c) const {
    if (hashed_) {
      // Multiplicative hashing of the cell coordinates (odd 64-bit constants), high bits mixed
      // down; only the spread matters, collisions are filtered by the exact tests.
      std::uint64_t x = 0;
      static constexpr std::uint64_t mult[3] = {0x9E3779B97F4A7C15ull, 0xC2B2AE3D27D4EB4Full,
                                                0x165667B19E3779F9ull};
      for (int k = 0; k < D; ++k) x ^= static_cast<std::uint64_t>(c[k]) * mult[k];
      x ^= x >> 29;
      return static_cast<std::size_t>(x & mask_);
    }
    std::int64_t b = 0;
    for (int k = 0; k < D; ++k) b += c[k] * stride_[k];
    return static_cast<std::size_t>(b);
  }

  /// Calls f(cell, bucket) for every cell the box row covers (odometer over D axes).
  template <int D, class F>
  void for_each_cell(const double* row, F&& f) const {
    std::array<std::int64_t, D> lo, hi, c;
    for (int k = 0; k < D; ++k) {
      lo[k] = cell_of(row[k], k);
      hi[k] = cell_of(row[D + k], k);
    }
    c = lo;
    while (true) {
      f(c, bucket_of<D>(c));
      int k = 0;
      while (k < D && ++c[k] > hi[k]) c[k] = lo[k], ++k;
      if (k == D) break;
    }
  }

  /// Counting sort of the objects' cell entries into buckets (CSR: offset, entry). Objects are
  /// visited backwards and placed at decreasing positions, so each bucket lists them ascending.
  template <int D>
  void build(const std::vector<double>& boxes, std::size_t count, const std::vector<char>* keep,
             std::size_t buckets, std::size_t entries, std::vector<index>& offset,
             std::vector<index>& entry) const {
    require(entries < static_cast<std::size_t>(std::numeric_limits<index>::max()),
            "pocm: too many cell entries (", entries, ")");
    offset.assign(buckets + 1, 0);
    entry.resize(entries);
    for (std::size_t o = 0; o < count; ++o)
      if (!keep || (*keep)[o])
        for_each_cell<D>(&boxes[2 * D * o],
                         [&](const std::array<std::int64_t, D>&, std::size_t b) { ++offset[b]; });
    for (std::size_t b = 1; b <= buckets; ++b) offset[b] += offset[b - 1];  // inclusive ends
    offset[buckets] = static_cast<index>(entries);
    for (std::size_t o = count; o-- > 0;)
      if (!keep || (*keep)[o])
        for_each_cell<D>(&boxes[2 * D * o], [&](const std::array<std::int64_t, D>&, std::size_t b) {
          entry[--offset[b]] = static_cast<index>(o);
        });
  }

  template <int D>
  static bool overlap(const double* a, const double* b) {
    for (int k = 0; k < D; ++k)
      if (!(a[k] <= b[D + k] && b[k] <= a[D + k])) return false;
    return true;
  }
  template <int D>
  static bool overlap_box(const double* a, const aabb<D>& b) {
    for (int k = 0; k < D; ++k)
      if (!(a[k] <= b.hi[k] && b.lo[k] <= a[D + k])) return false;
    return true;
  }
  /// The pair belongs to cell c when c holds the lower corner of the boxes' intersection.
  template <int D>
  bool owns(const std::array<std::int64_t, D>& c, const double* a, const double* b) const {
    for (int k = 0; k < D; ++k)
      if (cell_of(std::max(a[k], b[k]), k) != c[k]) return false;
    return true;
  }
  template <int D>
  bool owns_box(const std::array<std::int64_t, D>& c, const double* a, const aabb<D>& b) const {
    for (int k = 0; k < D; ++k)
      if (cell_of(std::max(a[k], b.lo[k]), k) != c[k]) return false;
    return true;
  }

  double fixed_cell_;
  statistics stats_;
  double inv_h_ = 1.0;
  bool hashed_ = false;
  std::size_t mask_ = 0;
  std::array<std::int64_t, 3> stride_{1, 1, 1};
  std::array<double, 3> origin_{0.0, 0.0, 0.0};
  std::vector<double> pbox_, fbox_;
  std::vector<char> fkeep_;
  std::vector<index> poffset_, pentry_, foffset_, fentry_;
};

static_assert(broad_phase<pocm, 2> && broad_phase<pocm, 3>);

}  // namespace bpcm
