#pragma once
// The command line of the example programs, on CLI11 (Debian's libcli11-dev): `--name value`
// options and `--name` switches declared by each program, `--help` (the synopsis and CLI11's list
// of options, exit status 0), and `bpcm:` errors for anything else, each naming the program:
//
//   bpcm: rsa_slope: unknown option '--x' (usage: rsa_slope [--time SECONDS] ...)
//   bpcm: rsa_slope: option --time needs a number, got 'abc'
//   bpcm: rsa_slope: option --time needs a value
//
// Values are checked by the program's handlers (number, positive, integer, choice below), which
// CLI11 calls once per option given, the last value winning when one is given twice. Parsing runs
// once at start-up; the handlers are std::function for that reason only.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <initializer_list>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"

namespace examples {

class command_line {
 public:
  /// `usage` is the synopsis after "usage: " that --help prints (and unknown options quote).
  command_line(std::string program, std::string usage)
      : program_(std::move(program)), usage_(std::move(usage)) {}

  /// An option that takes a value: `apply(text)` is called with it.
  command_line& option(std::string name, std::function<void(const std::string&)> apply) {
    entries_.push_back({std::move(name), true, std::move(apply), {}});
    return *this;
  }
  /// A switch without a value.
  command_line& flag(std::string name, std::function<void()> apply) {
    entries_.push_back({std::move(name), false, {}, std::move(apply)});
    return *this;
  }
  /// Appends to the usage text (for options added by shared helpers).
  void add_usage(const std::string& more) { usage_ += more; }

  /// Parses argv with CLI11 and calls the handlers; `--help`/`-h` prints the usage and exits
  /// with 0; anything CLI11 rejects becomes a bpcm::error naming the program.
  void parse(int argc, char** argv) const {
    CLI::App app("usage: " + usage_, program_);
    app.allow_extras(true);  // reported below, in the examples' own words
    for (const auto& e : entries_) {
      if (e.takes_value) {
        app.add_option_function<std::string>(e.name, e.on_value)
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
            ->type_name("VALUE");
      } else {
        app.add_flag_callback(e.name, e.on_flag);
      }
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::cout << app.help();
      std::exit(0);
    } catch (const CLI::ArgumentMismatch& e) {
      bpcm::fail(program_, ": option ", option_in(e.what()), " needs a value");
    } catch (const CLI::ParseError& e) {
      bpcm::fail(program_, ": ", e.what(), " (usage: ", usage_, ")");
    }
    const std::vector<std::string> rest = app.remaining();
    if (!rest.empty())
      bpcm::fail(program_, ": unknown option '", rest.front(), "' (usage: ", usage_, ")");
  }

  /// A finite number: the whole text must parse.
  double number(const std::string& option, const std::string& text) const {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    bpcm::require(used == text.size() && used > 0 && std::isfinite(v), program_, ": option ",
                  option, " needs a number, got '", text, "'");
    return v;
  }
  /// A number > 0.
  double positive(const std::string& option, const std::string& text) const {
    const double v = number(option, text);
    bpcm::require(v > 0.0, program_, ": ", option, " must be > 0, got ", text);
    return v;
  }
  /// An integer in [lo, hi].
  long long integer(const std::string& option, const std::string& text, long long lo,
                    long long hi) const {
    const double v = number(option, text);
    bpcm::require(
        v == std::floor(v) && v >= static_cast<double>(lo) && v <= static_cast<double>(hi),
        program_, ": ", option, " must be an integer in [", lo, ", ", hi, "], got ", text);
    return static_cast<long long>(v);
  }
  /// One of the given words.
  std::string choice(const std::string& option, const std::string& text,
                     std::initializer_list<const char*> words) const {
    std::string list;
    for (const char* w : words) {
      if (text == w) return text;
      list += list.empty() ? "" : ", ";
      list += w;
    }
    bpcm::fail(program_, ": ", option, " must be one of ", list, ", got '", text, "'");
  }

  const std::string& program() const { return program_; }
  const std::string& usage() const { return usage_; }

 private:
  struct entry {
    std::string name;
    bool takes_value;
    std::function<void(const std::string&)> on_value;
    std::function<void()> on_flag;
  };
  /// The declared option that a CLI11 message starts with (CLI11 names it first).
  std::string option_in(const std::string& message) const {
    for (const auto& e : entries_)
      if (message.rfind(e.name, 0) == 0) return e.name;
    return message;
  }
  std::string program_;
  std::string usage_;
  std::vector<entry> entries_;
};

/// The body of an example's main: runs `body()` (which returns the exit status) and turns an
/// error into its message on stderr and exit status 2, after what stdout already holds.
template <class Body>
int guarded_main(Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

}  // namespace examples
