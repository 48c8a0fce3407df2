#pragma once
/// \file
/// Recursive coordinate bisection of the particles among the ranks (Berger & Bokhari 1987): the
/// ranks of a subtree are split in two halves, ⌊n/2⌋ and ⌈n/2⌉, by a plane normal to the longest
/// side of the subtree's box, placed so that each half gets its share of the total weight. The
/// weights are integers (the work of a particle's contacts, mpi/distributed_dem.hpp), so their
/// sums are exact and every rank computes the same cuts. The cut of a subtree is found by
/// bisection on its coordinate, 48 halvings of the box side, all subtrees of one level in one
/// reduction per halving: 48 small reductions per level, log2(P) levels.
///
/// The outer sides of the leaves are open (a particle beyond the box of the last decomposition
/// still has an owner); a query for the ranks near a point walks the tree with the distance to
/// each subtree's box.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/mpi/communicator.hpp"

namespace bpcm::mpi {

template <int D>
class rcb_partition {
 public:
  /// A subtree: ranks [first, first + count); an inner one cuts along `axis` at `cut`
  /// (x[axis] < cut: `left`, else `right`).
  struct node {
    int first = 0, count = 1;
    int axis = -1;
    double cut = 0.0;
    int left = -1, right = -1;
    vec<D> lo, hi;  ///< the subtree's part of the decomposed box (for the choice of axis)
  };

  /// One rank owns everything.
  rcb_partition() { nodes_.push_back(node{0, 1, -1, 0.0, -1, -1, vec<D>::Zero(), vec<D>::Zero()}); }

  /// The cuts for the points `x` of every rank with weights `w`, inside the box [lo, hi].
  static rcb_partition build(communicator& comm, std::span<const vec<D>> x,
                             std::span<const long long> w, const vec<D>& lo, const vec<D>& hi) {
    rcb_partition p;
    p.nodes_.assign(1, node{0, comm.size(), -1, 0.0, -1, -1, lo, hi});
    std::vector<int> at(x.size(), 0);  // the subtree each point is in
    std::vector<int> level{0};
    while (!level.empty()) {
      std::vector<int> split;
      for (int k : level)
        if (p.nodes_[static_cast<std::size_t>(k)].count > 1) split.push_back(k);
      if (split.empty()) break;
      const std::size_t n = split.size();
      std::vector<int> slot(p.nodes_.size(), -1);
      for (std::size_t j = 0; j < n; ++j) slot[static_cast<std::size_t>(split[j])] = int(j);
      std::vector<long long> total(n, 0);
      std::vector<int> axis(n);
      std::vector<double> a(n), b(n);  // bisection bracket of every cut
      for (std::size_t j = 0; j < n; ++j) {
        const node& s = p.nodes_[static_cast<std::size_t>(split[j])];
        int longest = 0;
        for (int k = 1; k < D; ++k)
          if (s.hi[k] - s.lo[k] > s.hi[longest] - s.lo[longest]) longest = k;
        axis[j] = longest;
        a[j] = s.lo[longest];
        b[j] = s.hi[longest];
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        const int j = slot[static_cast<std::size_t>(at[i])];
        if (j >= 0) total[static_cast<std::size_t>(j)] += w[i];
      }
      comm.sum(total);
      std::vector<long long> below(n);
      for (int halving = 0; halving < 48; ++halving) {
        std::fill(below.begin(), below.end(), 0);
        for (std::size_t i = 0; i < x.size(); ++i) {
          const int j = slot[static_cast<std::size_t>(at[i])];
          if (j < 0) continue;
          const auto u = static_cast<std::size_t>(j);
          if (x[i][axis[u]] < 0.5 * (a[u] + b[u])) below[u] += w[i];
        }
        comm.sum(below);
        for (std::size_t j = 0; j < n; ++j) {
          const node& s = p.nodes_[static_cast<std::size_t>(split[j])];
          // The left half's share of the weight: ⌊count/2⌋ of count ranks (exact integers).
          const long long left_ranks = s.count / 2;
          const double mid = 0.5 * (a[j] + b[j]);
          if (below[j] * s.count < total[j] * left_ranks)
            a[j] = mid;
          else
            b[j] = mid;
        }
      }
      std::vector<int> next;
      for (std::size_t j = 0; j < n; ++j) {
        const int k = split[j];
        node s = p.nodes_[static_cast<std::size_t>(k)];
        s.axis = axis[j];
        s.cut = b[j];
        node l = s, r = s;
        l.count = s.count / 2;
        r.first = s.first + l.count;
        r.count = s.count - l.count;
        l.axis = r.axis = -1;
        l.hi[s.axis] = s.cut;
        r.lo[s.axis] = s.cut;
        s.left = static_cast<int>(p.nodes_.size());
        s.right = s.left + 1;
        p.nodes_[static_cast<std::size_t>(k)] = s;
        p.nodes_.push_back(l);
        p.nodes_.push_back(r);
        next.push_back(s.left);
        next.push_back(s.right);
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        const node& s = p.nodes_[static_cast<std::size_t>(at[i])];
        if (s.axis >= 0) at[i] = x[i][s.axis] < s.cut ? s.left : s.right;
      }
      level = next;
    }
    return p;
  }

  /// The rank that owns a point.
  int owner(const vec<D>& x) const {
    int k = 0;
    while (nodes_[static_cast<std::size_t>(k)].axis >= 0) {
      const node& s = nodes_[static_cast<std::size_t>(k)];
      k = x[s.axis] < s.cut ? s.left : s.right;
    }
    return nodes_[static_cast<std::size_t>(k)].first;
  }

  /// Calls fn(rank) for every rank whose region (open outer sides) is within `reach` of x.
  template <class Fn>
  void near(const vec<D>& x, double reach, Fn&& fn) const {
    std::array<double, D> gap{};  // distance to the current subtree's region along each axis
    walk(0, x, reach * reach, gap, fn);
  }

  const std::vector<node>& nodes() const { return nodes_; }

 private:
  template <class Fn>
  void walk(int k, const vec<D>& x, double reach2, std::array<double, D>& gap, Fn& fn) const {
    const node& s = nodes_[static_cast<std::size_t>(k)];
    if (s.axis < 0) {
      fn(s.first);
      return;
    }
    const auto visit = [&](int child, double g) {
      const double kept = gap[s.axis];
      gap[s.axis] = std::max(kept, g);
      double d2 = 0.0;
      for (double v : gap) d2 += v * v;
      if (d2 <= reach2) walk(child, x, reach2, gap, fn);
      gap[s.axis] = kept;
    };
    const double t = x[s.axis];
    visit(s.left, t >= s.cut ? t - s.cut : 0.0);
    visit(s.right, t < s.cut ? s.cut - t : 0.0);
  }

  std::vector<node> nodes_;
};

}  // namespace bpcm::mpi
