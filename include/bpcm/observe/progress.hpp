#pragma once
/// \file
/// A one-line progress report for long runs: simulated time / end time, steps per second,
/// particle count and the estimated time left, redrawn in place on a terminal. When standard
/// output is not a terminal (CI, a log file) it stays quiet except for the closing summary, so
/// logs are not flooded with carriage returns.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace bpcm {

class progress {
 public:
  using clock = std::chrono::steady_clock;

  /// `label` names the run; `interactive` defaults to "stdout is a terminal".
  explicit progress(std::string label, bool interactive = isatty(STDOUT_FILENO) != 0)
      : label_(std::move(label)), interactive_(interactive), start_(clock::now()), last_(start_) {}

  /// Reports the state after `steps` steps; redraws at most every `min_interval` seconds.
  void update(double time, double end_time, long long steps, long long particles,
              double min_interval = 0.25) {
    const auto now = clock::now();
    if (!interactive_ || std::chrono::duration<double>(now - last_).count() < min_interval) return;
    last_ = now;
    // printf, not "\r" + line(...): GCC 12 at -O3 inlines that operator+ into a caller's loop
    // and warns of an overlapping memcpy that cannot happen (-Wrestrict, an error with -Werror).
    std::printf("\r%s\033[K", line(time, end_time, steps, particles, now).c_str());
    std::fflush(stdout);
  }

  /// Ends the line (terminal) or prints one summary line (non-terminal).
  void finish(double time, double end_time, long long steps, long long particles) {
    const std::string text = line(time, end_time, steps, particles, clock::now());
    if (interactive_) {
      std::printf("\r%s\033[K\n", text.c_str());
    } else {
      std::printf("%s\n", text.c_str());
    }
    std::fflush(stdout);
  }

  /// The text of one report (exposed for tests).
  std::string line(double time, double end_time, long long steps, long long particles,
                   clock::time_point now) const {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(steps) / elapsed : 0.0;
    const double fraction = end_time > 0.0 ? time / end_time : 1.0;
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    char buffer[256];
    std::snprintf(buffer, sizeof buffer,
                  "%s: t = %.4g / %.4g s (%5.1f %%), %.3g steps/s, %lld particles, ETA %.0f s",
                  label_.c_str(), time, end_time, 100.0 * fraction, rate, particles,
                  eta > 0.0 ? eta : 0.0);
    return buffer;
  }

 private:
  std::string label_;
  bool interactive_;
  clock::time_point start_, last_;
};

}  // namespace bpcm
