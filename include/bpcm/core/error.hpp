#pragma once
/// \file
/// The one exception type of the library. Every message starts with "bpcm: " and names the
/// entity and the offending value, so that a user can find the bad input at once.

#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace bpcm {

class error : public std::runtime_error {
 public:
  explicit error(const std::string& what) : std::runtime_error("bpcm: " + what) {}
};

namespace detail {
/// Streams one part; a floating-point value is written in its shortest round-trip form
/// (0.7, not 0.69999999999999996) so that messages show the value the user typed.
template <class Part>
void put(std::ostringstream& out, Part&& part) {
  if constexpr (std::is_floating_point_v<std::remove_cvref_t<Part>>) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, part);
    out.write(buffer, result.ptr - buffer);
  } else {
    out << std::forward<Part>(part);
  }
}

template <class... Parts>
std::string concat(Parts&&... parts) {
  std::ostringstream out;
  out.precision(17);
  (put(out, std::forward<Parts>(parts)), ...);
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
