#pragma once
/// \file
/// The one exception type of the library. Every message starts with "bpcm: " and names the
/// entity and the offending value, so that a user can find the bad input at once.

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace bpcm {

class error : public std::runtime_error {
 public:
  explicit error(const std::string& what) : std::runtime_error("bpcm: " + what) {}
};

namespace detail {
template <class... Parts>
std::string concat(Parts&&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << std::forward<Parts>(parts));
  return out.str();
}
}  // namespace detail

/// Throws bpcm::error built from the streamed parts, e.g.
/// `fail("element ", e, " is inverted (signed volume ", v, ")")`.
template <class... Parts>
[[noreturn]] void fail(Parts&&... parts) {
  throw error(detail::concat(std::forward<Parts>(parts)...));
}

/// Throws unless `condition` holds.
template <class... Parts>
void require(bool condition, Parts&&... parts) {
  if (!condition) fail(std::forward<Parts>(parts)...);
}

}  // namespace bpcm
