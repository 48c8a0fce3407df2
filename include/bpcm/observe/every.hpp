#pragma once
/// \file
/// Periodic calls for `model::run_until(t, observers...)`: `every(interval, f)` thins an observer
/// to one call per `interval` of simulated time, e.g. frames (observe/frames.hpp) every 6 s and
/// the monitors (observe/monitors.hpp) every 0.5 s:
///
///     m.run_until(600.0, bpcm::every(6.0, frames), bpcm::every(0.5, globals));

#include <cmath>
#include <utility>

#include "bpcm/core/error.hpp"

namespace bpcm {

/// An observer that calls `f(model)` at t = start, start + interval, ...: the first step that
/// reaches each sample time calls it once (a step that jumps several sample times calls it once).
/// `F` is a reference when `every` was given an lvalue, so `every(dt, frames)` writes through
/// the caller's `frames` and its frame count stays right.
template <class F>
class sampled {
 public:
  sampled(double interval, F f, double start)
      : interval_(interval), next_(start), f_(std::forward<F>(f)) {
    require(interval > 0.0 && std::isfinite(interval), "every: interval must be > 0, got ",
            interval);
  }
  template <class Model>
  void operator()(Model& m) {
    if (!due(m)) return;
    f_(m);
    const double reached = m.time + 0.5 * m.time_step();
    while (next_ <= reached) next_ += interval_;
  }
  /// Whether this step reaches the next sample time (solve/observer.hpp): half a step of slack so
  /// that a sample time hit to round-off is not missed.
  template <class Model>
  bool due(const Model& m) const {
    return m.time + 0.5 * m.time_step() >= next_;
  }

 private:
  double interval_, next_;
  F f_;
};

template <class F>
sampled<F> every(double interval, F&& f, double start = 0.0) {
  return sampled<F>(interval, std::forward<F>(f), start);
}

}  // namespace bpcm
