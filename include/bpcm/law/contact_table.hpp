#pragma once
/// \file
/// The contact parameters of every pair of contact materials: one symmetric table, grown as
/// pairs are set, shared by the particle engine (solve/dem_system.hpp) and the coupled model
/// (solve/model.hpp). A pair that was never set is an error at its first use, named by its two
/// material ids, not a default that would silently change the physics.

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"

namespace bpcm {

template <class Params>
class contact_table {
 public:
  /// Parameters between contact materials a and b, in both orders.
  void set(int a, int b, const Params& p) {
    require(a >= 0 && b >= 0, "contact material ids must be >= 0, got ", a, " and ", b);
    const int n = std::max({a + 1, b + 1, materials_});
    if (n > materials_) {
      std::vector<Params> grown(cells(n));
      std::vector<char> grown_set(cells(n), 0);
      for (int i = 0; i < materials_; ++i)
        for (int j = 0; j < materials_; ++j) {
          grown[slot(i, j, n)] = std::move(params_[slot(i, j, materials_)]);
          grown_set[slot(i, j, n)] = set_[slot(i, j, materials_)];
        }
      params_.swap(grown);
      set_.swap(grown_set);
      materials_ = n;
    }
    params_[slot(a, b, n)] = params_[slot(b, a, n)] = p;
    set_[slot(a, b, n)] = set_[slot(b, a, n)] = 1;
  }

  /// The parameters of the pair (a, b), or nullptr when none were set.
  const Params* find(int a, int b) const {
    if (a < 0 || b < 0 || a >= materials_ || b >= materials_ || !set_[slot(a, b, materials_)])
      return nullptr;
    return &params_[slot(a, b, materials_)];
  }

  /// The parameters of the pair (a, b); a bpcm::error naming the pair when none were set.
  const Params& at(int a, int b) const {
    const Params* p = find(a, b);
    require(p != nullptr, "no contact parameters between contact materials ", a, " and ", b,
            " (call set_contact first)");
    return *p;
  }

  /// One more than the largest material id set so far.
  int materials() const { return materials_; }

  /// The parameters of material 0 with itself when it is the only material (the engines' fast
  /// path: no look-up per contact), else nullptr.
  const Params* only_material() const { return materials_ == 1 ? find(0, 0) : nullptr; }

  // ---- the stored form, for checkpoints (io/checkpoint.hpp) ----

  /// Row-major materials() × materials() parameters and their set flags.
  const std::vector<Params>& entries() const { return params_; }
  const std::vector<char>& entries_set() const { return set_; }

  /// A table from its stored form; the sizes must agree with `materials`.
  static contact_table restore(int materials, std::vector<Params> entries,
                               std::vector<char> entries_set) {
    require(materials >= 0 && entries.size() == cells(materials) &&
                entries_set.size() == entries.size(),
            "contact table: ", entries.size(), " entries and ", entries_set.size(), " flags for ",
            materials, " materials");
    contact_table t;
    t.materials_ = materials;
    t.params_ = std::move(entries);
    t.set_ = std::move(entries_set);
    return t;
  }

 private:
  static std::size_t cells(int n) {
    return static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  }
  static std::size_t slot(int a, int b, int n) {
    return static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b);
  }

  int materials_ = 0;
  std::vector<Params> params_;
  std::vector<char> set_;
};

}  // namespace bpcm
