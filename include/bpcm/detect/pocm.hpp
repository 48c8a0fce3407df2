#pragma once
/// \file
/// Particle-oriented cell mapping (POCM), the broad phase of the paper's §2: the boxes of
/// particles and block facets are mapped to the cells of a uniform background grid; each particle
/// is a master that checks the objects in the cells its own box covers.
///
/// Layout: a counting sort over cell buckets gives compressed (CSR) lists, particles per bucket
/// and facets per bucket, so there is no per-cell allocation and no map. When the grid of the
/// particle region has at most a few cells per box entry it is stored densely (bucket = linear
/// cell number); otherwise cells are hashed into a table of about twice the number of entries,
/// so that empty cells cost nothing however far apart the particles are. Facet boxes are
/// clipped to the particle region first: a cell no particle covers is never queried.
///
/// Locality: the particles are first ordered by the cell of their box's lower corner (one more
/// counting sort), and the grid and the masters work on that order, so that a master's
/// neighbours are near it in memory whatever the order of the caller's store. The candidates
/// are mapped back to the caller's indices and put in the contract's sorted order by a counting
/// sort on the first index. Every pass is linear in the number of objects and pairs.
///
/// Each pair is reported once: only from the cell that holds the lower corner of the two boxes'
/// intersection (a cell both boxes cover), and for particle pairs only by the master that comes
/// first in the sorted order. So no duplicate removal is needed, and hashing collisions only add
/// box tests, never pairs. That cell is found without arithmetic: each entry carries D bits
/// saying along which axes its box starts in that cell, and the intersection starts in the cell
/// exactly when, along every axis, the master or the other box does; entries that cannot pass
/// are skipped before their box is loaded.
///
/// Cell size: by default the widest particle box 2 (R_max + margin). A master then covers at most
/// 2^D cells; the number of entries visited per master, (1 + w/h)^D cells × ρ h^D (1 + w/h)^D
/// entries for box width w, is smallest at h = w. With radii spread 1:10 a smaller cell (the
/// mean width) was measured slower (docs/performance.md): the few large particles then cover
/// many cells each.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/brute_force.hpp"
#include "bpcm/detect/candidates.hpp"

namespace bpcm {

class pocm {
 public:
  /// `cell_size` > 0 fixes the cell edge length; 0 chooses it from the radii at every call.
  /// The widest particle region the grid holds, in cells per axis. Cell indices are int64 and
  /// the float-to-integer conversion is undefined past 2^63 ≈ 9.2e18; 1e18 leaves room for the
  /// + 1 of the cell counts. With the default cell size (the widest particle box), particles of
  /// radius 0.1 m may lie up to 2e17 m apart.
  static constexpr double max_cells_per_axis = 1e18;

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
    const std::size_t n = centres.size();
    stats_ = {};
    if (n == 0) {
      out.clear();
      return;
    }
    require(n < (std::size_t{1} << (30 - D)) && facet_boxes.size() < (std::size_t{1} << (30 - D)),
            "pocm: too many objects (", n, " particles, ", facet_boxes.size(), " facets)");

    // The particle region and the cell size.
    std::array<double, D> region_lo, region_hi;
    region_lo.fill(std::numeric_limits<double>::infinity());
    region_hi.fill(-std::numeric_limits<double>::infinity());
    double max_width = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const aabb<D> b = particle_box<D>(centres[i], radii[i], margin);
      for (int k = 0; k < D; ++k) {
        region_lo[k] = std::min(region_lo[k], b.lo[k]);
        region_hi[k] = std::max(region_hi[k], b.hi[k]);
      }
      max_width = std::max(max_width, 2.0 * (radii[i] + margin));
    }
    const double h = fixed_cell_ > 0.0 ? fixed_cell_ : max_width;
    inv_h_ = 1.0 / h;
    for (int k = 0; k < D; ++k) origin_[k] = region_lo[k];
    // Every cell index below is (x - region_lo) / h of a coordinate inside the region, converted
    // to int64: that conversion is undefined beyond 2^63, so a region wider than
    // max_cells_per_axis cells is rejected here (also when the width overflows to infinity).
    // Rejected rather than clamped: such coordinates come from a run that has blown up, and
    // clamped cells would silently drop or invent contacts.
    for (int k = 0; k < D; ++k)
      if (!((region_hi[k] - region_lo[k]) * inv_h_ < max_cells_per_axis))
        fail_region<D>(centres, radii, margin, k, h, region_lo[k], region_hi[k]);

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

    // Particle boxes (caller's order for now), entry counts, and the bucket layout.
    // Entry counts are summed in double (exact below 2^53): a product of D per-axis counts of
    // up to max_cells_per_axis would wrap around in size_t.
    pbox_.resize(2 * D * n);
    double particle_cells = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const aabb<D> b = particle_box<D>(centres[i], radii[i], margin);
      double* row = &pbox_[2 * D * i];
      for (int k = 0; k < D; ++k) row[k] = b.lo[k], row[D + k] = b.hi[k];
      particle_cells += cell_count<D>(row);
    }
    double facet_cells = 0.0;
    for (std::size_t f = 0; f < m; ++f)
      if (fkeep_[f]) facet_cells += cell_count<D>(&fbox_[2 * D * f]);
    require(particle_cells + facet_cells < static_cast<double>(std::numeric_limits<index>::max()),
            "pocm: too many cell entries (", particle_cells + facet_cells, ") for cell size ", h);
    const auto entries = static_cast<std::size_t>(particle_cells);
    const auto fentries = static_cast<std::size_t>(facet_cells);
    double dense_cells = 1.0;
    std::array<std::int64_t, D> cells_per_axis;
    for (int k = 0; k < D; ++k) {
      const double c = std::floor((region_hi[k] - region_lo[k]) * inv_h_) + 1.0;
      cells_per_axis[k] = static_cast<std::int64_t>(c);
      dense_cells *= c;
    }
    const double total = static_cast<double>(entries + fentries + n);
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

    // Spatial order: particles sorted by the bucket of their lower corner (counting sort).
    offset_.assign(buckets + 1, 0);
    corner_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::array<std::int64_t, D> c;
      for (int k = 0; k < D; ++k) c[k] = cell_of(pbox_[2 * D * i + k], k);
      corner_[i] = static_cast<index>(bucket_of<D>(c));
      ++offset_[static_cast<std::size_t>(corner_[i]) + 1];
    }
    for (std::size_t b = 1; b <= buckets; ++b) offset_[b] += offset_[b - 1];
    order_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      order_[static_cast<std::size_t>(offset_[static_cast<std::size_t>(corner_[i])]++)] =
          static_cast<index>(i);
    sbox_.resize(2 * D * n);
    for (std::size_t r = 0; r < n; ++r)
      std::copy_n(&pbox_[2 * D * static_cast<std::size_t>(order_[r])], 2 * D, &sbox_[2 * D * r]);

    build<D>(sbox_, n, nullptr, buckets, entries, poffset_, pentry_);
    build<D>(fbox_, m, &fkeep_, buckets, fentries, foffset_, fentry_);

    // Both lists of a bucket in one record: one memory access per cell visited.
    bucket_span_.resize(buckets);
    for (std::size_t b = 0; b < buckets; ++b)
      bucket_span_[b] = {poffset_[b], poffset_[b + 1], foffset_[b], foffset_[b + 1]};

    // Each particle as master, in spatial order: the cells its box covers, the objects there.
    constexpr unsigned full_mask = (1u << D) - 1;
    pp_.clear();
    pf_.clear();
    for (std::size_t rr = 0; rr < n; ++rr) {
      const index r = static_cast<index>(rr);
      const index me = order_[rr];
      const double* bi = &sbox_[2 * D * rr];
      for_each_cell<D>(bi, [&](unsigned corner, std::size_t bucket) {
        // The pair belongs to this cell when it holds the lower corner of the two boxes'
        // intersection: along each axis one of the two boxes must start in this cell. The
        // other object must supply the axes the master does not.
        const index need = static_cast<index>(full_mask ^ corner);
        const std::array<index, 4>& span = bucket_span_[bucket];
        // Entries are ascending: walk down and stop at the master (pairs with s > r only).
        for (index e = span[1] - 1; e >= span[0]; --e) {
          const index packed = pentry_[static_cast<std::size_t>(e)];
          const index s = packed >> D;
          if (s <= r) break;
          if ((packed & need) != need) continue;
          const double* bj = &sbox_[2 * D * static_cast<std::size_t>(s)];
          if (overlap<D>(bi, bj)) {
            const index other = order_[static_cast<std::size_t>(s)];
            pp_.emplace_back(std::min(me, other), std::max(me, other));
          }
        }
        for (index e = span[2]; e < span[3]; ++e) {
          const index packed = fentry_[static_cast<std::size_t>(e)];
          if ((packed & need) != need) continue;
          const index f = packed >> D;
          // The exact test uses the unclipped facet box (the predicate of brute_force). Its
          // lower corner is clipped to the particle region, which holds every master box, so
          // the corner mask of the clipped box decides ownership as the unclipped one would.
          if (overlap_box<D>(bi, facet_boxes[static_cast<std::size_t>(f)])) pf_.emplace_back(me, f);
        }
      });
    }
    sort_by_first(pp_, n, out.particle_particle);
    sort_by_first(pf_, n, out.particle_facet);
    if (hashed_) {
      // A hashed bucket also holds entries of other cells (collisions) whose corner masks
      // belong to those cells, so a pair can pass the ownership test in two cells. The owner
      // cell always reports it; the sorted lists drop the repeats in one pass.
      unique_sorted(out.particle_particle);
      unique_sorted(out.particle_facet);
    }
  }

 private:
  std::int64_t cell_of(double x, int k) const {
    return static_cast<std::int64_t>((x - origin_[k]) * inv_h_);  // x ≥ origin: truncation = floor
  }

  template <int D>
  double cell_count(const double* row) const {
    double c = 1.0;
    for (int k = 0; k < D; ++k)
      c *= static_cast<double>(cell_of(row[D + k], k) - cell_of(row[k], k) + 1);
    return c;
  }

  /// The error for a region too wide for the grid, naming the particles at both ends of axis k.
  template <int D>
  [[noreturn]] static void fail_region(span_of<vec<D>> centres, span_of<double> radii,
                                       double margin, int k, double h, double lo, double hi) {
    const std::size_t n = centres.size();
    std::size_t first = n, last = n;  // the first particle at each end
    for (std::size_t i = 0; i < n; ++i) {
      const aabb<D> b = particle_box<D>(centres[i], radii[i], margin);
      if (first == n && b.lo[k] == lo) first = i;
      if (last == n && b.hi[k] == hi) last = i;
    }
    const char axis = "xyz"[k];
    fail("pocm: particles ", first, " (", axis, " = ", centres[first][k], ", radius ", radii[first],
         ") and ", last, " (", axis, " = ", centres[last][k], ", radius ", radii[last], ") span ",
         (hi - lo) / h, " cells of ", h, " along ", axis, ", more than the grid's ",
         max_cells_per_axis, " (coordinates this far apart mean the run has blown up)");
  }

  template <int D>
  std::size_t bucket_of(const std::array<std::int64_t, D>& c) const {
    if (hashed_) {
      // Multiplicative hashing of the cell coordinates (odd 64-bit constants), high bits mixed
      // down; only the spread matters, collisions are filtered by the exact tests.
      static constexpr std::uint64_t mult[3] = {0x9E3779B97F4A7C15ull, 0xC2B2AE3D27D4EB4Full,
                                                0x165667B19E3779F9ull};
      std::uint64_t x = 0;
      for (int k = 0; k < D; ++k) x ^= static_cast<std::uint64_t>(c[k]) * mult[k];
      x ^= x >> 29;
      return static_cast<std::size_t>(x & mask_);
    }
    std::int64_t b = 0;
    for (int k = 0; k < D; ++k) b += c[k] * stride_[k];
    return static_cast<std::size_t>(b);
  }

  /// Calls f(corner mask, bucket) for every cell the box row covers (odometer over D axes).
  template <int D, class F>
  void for_each_cell(const double* row, F&& f) const {
    std::array<std::int64_t, D> lo, hi, c;
    for (int k = 0; k < D; ++k) {
      lo[k] = cell_of(row[k], k);
      hi[k] = cell_of(row[D + k], k);
    }
    c = lo;
    while (true) {
      unsigned corner = 0;  // bit k: this cell holds the box's lower corner along axis k
      for (int k = 0; k < D; ++k) corner |= static_cast<unsigned>(c[k] == lo[k]) << k;
      f(corner, bucket_of<D>(c));
      int k = 0;
      while (k < D && ++c[k] > hi[k]) c[k] = lo[k], ++k;
      if (k == D) break;
    }
  }

  /// Counting sort of the objects' cell entries into buckets (CSR: offset, entry). Objects are
  /// visited backwards and placed at decreasing positions, so each bucket lists them ascending.
  /// An entry packs the object and its corner mask: (object << D) | mask.
  template <int D>
  void build(const std::vector<double>& boxes, std::size_t count, const std::vector<char>* keep,
             std::size_t buckets, std::size_t entries, std::vector<index>& offset,
             std::vector<index>& entry) const {
    offset.assign(buckets + 1, 0);
    entry.resize(entries);
    for (std::size_t o = 0; o < count; ++o)
      if (!keep || (*keep)[o])
        for_each_cell<D>(&boxes[2 * D * o], [&](unsigned, std::size_t b) { ++offset[b]; });
    for (std::size_t b = 1; b <= buckets; ++b) offset[b] += offset[b - 1];  // inclusive ends
    offset[buckets] = static_cast<index>(entries);
    for (std::size_t o = count; o-- > 0;)
      if (!keep || (*keep)[o])
        for_each_cell<D>(&boxes[2 * D * o], [&](unsigned corner, std::size_t b) {
          entry[static_cast<std::size_t>(--offset[b])] =
              static_cast<index>((o << D) | static_cast<std::size_t>(corner));
        });
  }

  /// Counting sort of pairs by their first index, then each run sorted by the second (runs are a
  /// few pairs long): the contract's lexicographic order in linear time.
  void sort_by_first(const std::vector<std::pair<index, index>>& in, std::size_t n,
                     std::vector<std::pair<index, index>>& out) {
    run_.assign(n + 1, 0);
    for (const auto& p : in) ++run_[static_cast<std::size_t>(p.first) + 1];
    for (std::size_t i = 1; i <= n; ++i) run_[i] += run_[i - 1];
    out.resize(in.size());  // keeps the caller's capacity and contents: no zero fill per call
    for (const auto& p : in)
      out[static_cast<std::size_t>(run_[static_cast<std::size_t>(p.first)]++)] = p;
    // run_[i] is now the end of run i (= start of run i + 1).
    std::size_t begin = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto end = static_cast<std::size_t>(run_[i]);
      for (std::size_t a = begin + 1; a < end; ++a)
        for (std::size_t b = a; b > begin && out[b].second < out[b - 1].second; --b)
          std::swap(out[b], out[b - 1]);
      begin = end;
    }
  }

  static void unique_sorted(std::vector<std::pair<index, index>>& v) {
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  // Closed-interval overlap, evaluated without early exits (fewer mispredicted branches): the
  // comparisons are combined as integers with `&` on purpose, so that no `&&` short-circuits.
  template <int D>
  static bool overlap(const double* a, const double* b) {
    unsigned ok = 1;
    for (int k = 0; k < D; ++k)
      ok &= static_cast<unsigned>(a[k] <= b[D + k]) & static_cast<unsigned>(b[k] <= a[D + k]);
    return ok != 0;
  }
  template <int D>
  static bool overlap_box(const double* a, const aabb<D>& b) {
    unsigned ok = 1;
    for (int k = 0; k < D; ++k)
      ok &= static_cast<unsigned>(a[k] <= b.hi[k]) & static_cast<unsigned>(b.lo[k] <= a[D + k]);
    return ok != 0;
  }
  double fixed_cell_;
  statistics stats_;
  double inv_h_ = 1.0;
  bool hashed_ = false;
  std::size_t mask_ = 0;
  std::array<std::int64_t, 3> stride_{1, 1, 1};
  std::array<double, 3> origin_{0.0, 0.0, 0.0};
  std::vector<double> pbox_, sbox_, fbox_;
  std::vector<char> fkeep_;
  std::vector<index> corner_, order_, offset_, run_;
  std::vector<index> poffset_, pentry_, foffset_, fentry_;
  std::vector<std::pair<index, index>> pp_, pf_;
  std::vector<std::array<index, 4>> bucket_span_;
};

static_assert(broad_phase<pocm, 2> && broad_phase<pocm, 3>);

}  // namespace bpcm
