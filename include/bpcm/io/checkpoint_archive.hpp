#pragma once
/// \file
/// How a checkpoint stores a field (io/checkpoint.hpp): the two archives that visit the field
/// lists of the components, checkpoint_writer, which appends each field to bytes, and
/// checkpoint_reader, which reads it back with the checks that need the field alone. A field is
/// stored by its type: a plain value (numbers, flags, fixed-size Eigen objects, aggregates of
/// them) as its bytes, a vector or string as a 64-bit count and its elements, a pair as its two
/// members, the RNG as its standard text form, a contact history as its keys and states, the
/// contact table as its material count, entries and set flags.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_table.hpp"

namespace bpcm::detail {

/// Types stored as their bytes: plain aggregates of numbers and fixed-size Eigen objects (which
/// own no memory, so their bytes are their value).
template <class T>
concept checkpoint_plain = std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;

/// The archive that stores fields: `w(name, field)` appends the field (see the file comment for
/// how each type is stored).
class checkpoint_writer {
 public:
  template <checkpoint_plain T>
  void operator()(const char*, const T& value) {
    append(&value, sizeof(T));
  }
  template <class T>
  void operator()(const char* what, const std::vector<T>& values) {
    (*this)(what, static_cast<std::uint64_t>(values.size()));
    if constexpr (checkpoint_plain<T>) {
      if (!values.empty()) append(values.data(), values.size() * sizeof(T));
    } else {
      for (const T& v : values) (*this)(what, v);
    }
  }
  void operator()(const char* what, const std::string& s) {
    (*this)(what, std::vector<char>(s.begin(), s.end()));
  }
  template <class A, class B>
  void operator()(const char* what, const std::pair<A, B>& p) {
    (*this)(what, p.first), (*this)(what, p.second);
  }
  void operator()(const char* what, const std::mt19937_64& rng) {
    std::ostringstream text;
    text << rng;  // the standard text form of the engine state
    (*this)(what, text.str());
  }
  template <class S>
  void operator()(const char* what, const contact_history<S>& h) {
    const auto keys = h.keys();
    std::vector<S> states;
    for (index i = 0; i < h.size(); ++i) states.push_back(h.state(i));
    (*this)(what, std::vector<contact_key>(keys.begin(), keys.end())), (*this)(what, states);
  }
  template <class P>
  void operator()(const char* what, const contact_table<P>& t) {
    (*this)(what, t.materials()), (*this)(what, t.entries()), (*this)(what, t.entries_set());
  }

  std::vector<unsigned char> bytes;

 private:
  void append(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    bytes.insert(bytes.end(), p, p + n);
  }
};

/// The archive that loads fields: `r(name, field)` reads what checkpoint_writer stored, with the
/// checks that need the field alone (enough bytes left, flags 0 or 1, sorted history keys). It
/// notes where each named field starts, so that later checks on several fields can name a byte.
class checkpoint_reader {
 public:
  checkpoint_reader(std::span<const unsigned char> payload, std::string source, std::size_t base)
      : data_(payload), source_(std::move(source)), base_(base) {}

  template <checkpoint_plain T>
  void operator()(const char* what, T& value) {
    mark(what);
    take(&value, sizeof(T), what);
  }
  /// A flag, looked at as a byte: loading a bool that holds another value than 0 or 1 is
  /// undefined.
  void operator()(const char* what, bool& flag) {
    std::uint8_t byte = 0;
    (*this)(what, byte);
    check(byte <= 1, what, what, " is not 0 or 1");
    flag = byte != 0;
  }
  template <class T>
  void operator()(const char* what, std::vector<T>& values) {
    mark(what);
    const std::size_t at = pos_;
    std::uint64_t count = 0;
    take(&count, sizeof count, what);
    // The count is bounded by the bytes left (an element that is not plain takes at least a
    // byte), so a corrupted count cannot ask for huge memory.
    const std::size_t each = checkpoint_plain<T> ? sizeof(T) : 1;
    if (count > left() / each)
      error_at(at, what, ": ", count, " entries of ", each, " bytes declared, only ", left(),
               " bytes left");
    values.resize(static_cast<std::size_t>(count));
    if constexpr (checkpoint_plain<T>) {
      if (count > 0) take(values.data(), values.size() * sizeof(T), what);
    } else {
      for (T& v : values) (*this)(what, v);
    }
  }
  void operator()(const char* what, std::string& s) {
    std::vector<char> chars;
    (*this)(what, chars);
    s.assign(chars.begin(), chars.end());
  }
  template <class A, class B>
  void operator()(const char* what, std::pair<A, B>& p) {
    (*this)(what, p.first), (*this)(what, p.second);
  }
  void operator()(const char* what, std::mt19937_64& rng) {
    std::string text;
    (*this)(what, text);
    std::istringstream in(text);
    in >> rng;
    check(!in.fail(), what, what, " does not parse");
  }
  template <class S>
  void operator()(const char* what, contact_history<S>& h) {
    std::vector<contact_key> keys;
    std::vector<S> states;
    (*this)(what, keys), (*this)(what, states);
    check(keys.size() == states.size(), what, what, ": ", keys.size(), " keys but ", states.size(),
          " states");
    for (std::size_t i = 1; i < keys.size(); ++i)
      check(keys[i - 1] < keys[i], what, what, ": keys not sorted at ", i);
    h.clear();
    h.merge(keys);
    for (std::size_t i = 0; i < keys.size(); ++i) h.state(static_cast<index>(i)) = states[i];
  }
  template <class P>
  void operator()(const char* what, contact_table<P>& t) {
    int materials = 0;
    std::vector<P> entries;
    std::vector<char> set;
    (*this)(what, materials), (*this)(what, entries), (*this)(what, set);
    check(materials >= 0 && entries.size() == std::size_t(materials) * std::size_t(materials) &&
              set.size() == entries.size(),
          what, what, " of ", entries.size(), " entries for ", materials, " materials");
    t = contact_table<P>::restore(materials, std::move(entries), std::move(set));
  }

  /// Checks a condition on fields already read; an error names the byte where field `at` starts.
  template <class... Parts>
  void check(bool condition, const char* at, Parts&&... parts) const {
    if (!condition) error_at(start_of(at), std::forward<Parts>(parts)...);
  }
  template <class... Parts>
  [[noreturn]] void error_at(std::size_t at, Parts&&... parts) const {
    fail(source_, ": byte ", base_ + at, ": ", std::forward<Parts>(parts)...);
  }
  std::size_t position() const { return pos_; }
  const std::string& source() const { return source_; }
  bool done() const { return pos_ == data_.size(); }

 private:
  std::size_t left() const { return data_.size() - pos_; }
  void take(void* out, std::size_t n, const char* what) {
    if (left() < n)
      error_at(pos_, "truncated payload: ", what, " needs ", n, " bytes, ", left(), " left");
    std::memcpy(out, data_.data() + pos_, n);
    pos_ += n;
  }
  void mark(const char* what) { starts_.emplace_back(what, pos_); }
  std::size_t start_of(const char* what) const {
    for (const auto& [name, at] : starts_)
      if (std::strcmp(name, what) == 0) return at;
    return pos_;
  }
  std::span<const unsigned char> data_;
  std::string source_;
  std::size_t base_;
  std::size_t pos_ = 0;
  std::vector<std::pair<const char*, std::size_t>> starts_;  // where each named field starts
};

}  // namespace bpcm::detail
