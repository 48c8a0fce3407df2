#pragma once
/// \file
/// The per-contact state (shear force, bond strengths, ...) carried from step to step, keyed by
/// (a, b, kind): a particle pair (a < b) or a particle a and a block cell b. Keys are kept sorted;
/// each detection hands the new sorted key list to merge(), which carries the state of every
/// contact that persists and starts the others fresh in one linear pass. The result does not
/// depend on hashing or on the order in which contacts were found.

#include <algorithm>
#include <compare>
#include <concepts>
#include <cstddef>
#include <span>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/law/contact_kinematics.hpp"

namespace bpcm {

struct contact_key {
  index a = no_index;
  index b = no_index;
  contact_kind kind = contact_kind::particle_particle;
  friend auto operator<=>(const contact_key&, const contact_key&) = default;
};

/// contact_key's order, (a, b, kind) lexicographically, written out for the loops that compare
/// a key per contact every step: GCC leaves the defaulted <=> out of line there.
inline bool key_less(const contact_key& x, const contact_key& y) {
  if (x.a != y.a) return x.a < y.a;
  if (x.b != y.b) return x.b < y.b;
  return x.kind < y.kind;
}

template <class State>
class contact_history {
 public:
  index size() const { return static_cast<index>(keys_.size()); }
  std::span<const contact_key> keys() const { return keys_; }
  State& state(index i) { return states_[i]; }
  const State& state(index i) const { return states_[i]; }

  /// The state of `key`, or nullptr when there is no such contact.
  const State* find(const contact_key& key) const {
    auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
    if (it == keys_.end() || *it != key) return nullptr;
    return &states_[static_cast<std::size_t>(it - keys_.begin())];
  }

  /// Adds or replaces the contact `key` with `s` (e.g. a new bond).
  void insert(const contact_key& key, const State& s) {
    auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
    const auto pos = it - keys_.begin();
    if (it != keys_.end() && *it == key) {
      states_[static_cast<std::size_t>(pos)] = s;
      return;
    }
    keys_.insert(it, key);
    states_.insert(states_.begin() + pos, s);
  }

  /// The history of `keys` (sorted, without duplicates) with their `states`, one each.
  static contact_history of(std::span<const contact_key> keys, std::span<const State> states) {
    require(keys.size() == states.size(), "contact_history: ", keys.size(), " keys but ",
            states.size(), " states");
    contact_history h;
    h.merge(keys);
    std::copy(states.begin(), states.end(), h.states_.begin());
    return h;
  }

  /// Makes `keys` (sorted, without duplicates) the contact set: persisting contacts keep their
  /// state, new ones start from `fresh`, vanished ones are dropped.
  void merge(std::span<const contact_key> keys, const State& fresh = State{}) {
    merge(
        keys, [](std::size_t, std::size_t, const contact_key&) { return false; }, fresh);
  }

  /// As merge(keys, fresh), but a new contact takes over the state of a vanished one of the same
  /// first body and kind (the same particle or spring, on another cell or facet) where
  /// `carries(new_index, old_index, old_key)` says so (new_index into `keys`, old_index into the
  /// keys before the merge): a contact that moved on to the next feature keeps its history. Each
  /// vanished state goes to one new contact at most, the first that takes it in key order.
  template <class Carries>
  requires std::predicate<Carries&, std::size_t, std::size_t, const contact_key&>
  void merge(std::span<const contact_key> keys, Carries&& carries, const State& fresh = State{}) {
    for (std::size_t i = 1; i < keys.size(); ++i)
      require(keys[i - 1] < keys[i], "contact_history: keys are not sorted and unique at ", i,
              " (a ", keys[i].a, ", b ", keys[i].b, ")");
    next_keys_.assign(keys.begin(), keys.end());
    next_states_.clear();
    next_states_.reserve(keys.size());
    kept_.assign(keys_.size(), 0);
    fresh_.clear();
    started_ = 0;
    std::size_t old = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const contact_key& k = keys[i];
      while (old < keys_.size() && keys_[old] < k) ++old;
      if (old < keys_.size() && keys_[old] == k) {
        next_states_.push_back(states_[old]);
        kept_[old] = 1;
      } else {
        next_states_.push_back(fresh);
        fresh_.push_back(i);
      }
    }
    for (const std::size_t i : fresh_) {
      const contact_key& k = keys[i];
      ++started_;
      const auto first =
          std::lower_bound(keys_.begin(), keys_.end(), contact_key{k.a, no_index},
                           [](const contact_key& x, const contact_key& y) { return x.a < y.a; });
      for (auto it = first; it != keys_.end() && it->a == k.a; ++it) {
        const auto o = static_cast<std::size_t>(it - keys_.begin());
        if (kept_[o] || it->kind != k.kind || !carries(i, o, *it)) continue;
        next_states_[i] = states_[o];
        kept_[o] = 1;
        --started_;
        break;
      }
    }
    keys_.swap(next_keys_);
    states_.swap(next_states_);
  }

  void clear() {
    keys_.clear();
    states_.clear();
  }

  /// Contacts of the last merge that started fresh: new, and not carried on from a vanished one.
  std::size_t started() const { return started_; }

 private:
  std::vector<contact_key> keys_, next_keys_;
  std::vector<State> states_, next_states_;
  std::vector<char> kept_;          // merge(): old contacts that persist or were taken over
  std::vector<std::size_t> fresh_;  // merge(): new contacts
  std::size_t started_ = 0;         // merge(): new contacts that took over no history
};

}  // namespace bpcm
