#pragma once
/// \file
/// A line-oriented tokenizer for the text formats the library reads (Gmsh meshes, LAMMPS data
/// files): it splits each line into whitespace-separated fields, parses numbers strictly, and
/// remembers the line number so that every error names the file and line
/// (`bpcm: mesh.msh:17: expected ...`).

#include <charconv>
#include <cmath>
#include <istream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"

namespace bpcm::detail {

/// Line-oriented tokenizer that remembers where it is, so that every error can name the line.
class line_reader {
 public:
  /// `comment` (0: none) starts a comment that runs to the end of the line.
  line_reader(std::istream& in, std::string source, char comment = 0)
      : in_(in), source_(std::move(source)), comment_(comment) {}

  /// Skips one raw line whatever it holds (a title line); false at the end of the input.
  bool skip_line() {
    if (!std::getline(in_, text_)) return false;
    ++line_;
    return true;
  }

  /// Advances to the next non-blank line; false at the end of the input.
  bool advance() {
    while (std::getline(in_, text_)) {
      ++line_;
      if (!text_.empty() && text_.back() == '\r') text_.pop_back();
      if (comment_ != 0) {
        const auto hash = text_.find(comment_);
        if (hash != std::string::npos) text_.erase(hash);
      }
      split();
      if (!tokens_.empty()) return true;
    }
    tokens_.clear();
    at_end_ = true;
    return false;
  }

  /// Advances to the next line, which must hold `what`; a truncated file fails here.
  const std::vector<std::string_view>& next(std::string_view what) {
    if (!advance()) error("unexpected end of file, expected ", what);
    return tokens_;
  }

  /// Advances to the next line, which must have exactly `count` fields describing `what`.
  const std::vector<std::string_view>& next(std::size_t count, std::string_view what) {
    next(what);
    if (tokens_.size() != count)
      error("expected ", what, " (", count, " field", count == 1 ? "" : "s", "), got ",
            tokens_.size(), " field", tokens_.size() == 1 ? "" : "s", ": '", text_, "'");
    return tokens_;
  }

  template <class Int>
  Int integer(std::string_view token, std::string_view what) const {
    Int value{};
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size())
      error("expected ", what, " (an integer), got '", token, "'");
    return value;
  }

  double real(std::string_view token, std::string_view what) const {
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value))
      error("expected ", what, " (a finite number), got '", token, "'");
    return value;
  }

  template <class... Parts>
  [[noreturn]] void error(Parts&&... parts) const {
    fail(source_, ":", line_, ": ", std::forward<Parts>(parts)...);
  }
  template <class... Parts>
  [[noreturn]] void error_at(int line, Parts&&... parts) const {
    fail(source_, ":", line, ": ", std::forward<Parts>(parts)...);
  }

  const std::vector<std::string_view>& tokens() const { return tokens_; }
  const std::string& text() const { return text_; }
  int line() const { return line_; }
  bool at_end() const { return at_end_; }

 private:
  void split() {
    tokens_.clear();
    const std::string_view s(text_);
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
      if (i > start) tokens_.push_back(s.substr(start, i - start));
    }
  }

  std::istream& in_;
  std::string source_;
  char comment_ = 0;
  std::string text_;
  std::vector<std::string_view> tokens_;
  int line_ = 0;
  bool at_end_ = false;
};

}  // namespace bpcm::detail
