#pragma once
// Helpers that several test files share: the message of the bpcm::error a call throws, and a
// checked text substitution for building bad inputs from good ones. One definition here keeps
// each module's test files compilable as one translation unit (tests/CMakeLists.txt).
#include <doctest/doctest.h>
#include <bpcm/core/error.hpp>

#include <string>

namespace bpcm::test {

/// The what() of the bpcm::error that `f()` throws, or "(no error)" when it returns.
std::string message_of(auto&& f) {
  try {
    f();
  } catch (const bpcm::error& e) {
    return e.what();
  }
  return "(no error)";
}

/// `text` with its first `from` replaced by `to`; `from` must occur.
inline std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace bpcm::test
