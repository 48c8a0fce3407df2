#pragma once
/// \file
/// Checkpoints during a run: `checkpoint_every` is an observer for `model::run_until` that writes
/// the checkpoint file of io/checkpoint.hpp at a fixed interval of simulated time
/// (docs/reliability.md).

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/io/checkpoint.hpp"
#include "bpcm/solve/model.hpp"

namespace bpcm {

/// Observer for model::run_until: a checkpoint every `interval` seconds of simulated time, into
/// `folder/<stem>.bpcm` (replaced atomically each time, so the last good one survives a crash)
/// or, with `keep_all`, into `folder/<stem>_<step>.bpcm`. The next due time is derived from the
/// model's clock, so an observer made after a restart carries on the same schedule.
struct checkpoint_every {
  double interval;
  std::filesystem::path folder;
  std::string stem = "checkpoint";
  bool keep_all = false;
  std::vector<std::filesystem::path> written;

  checkpoint_every(double seconds, std::filesystem::path out, std::string name = "checkpoint",
                   bool keep = false)
      : interval(seconds), folder(std::move(out)), stem(std::move(name)), keep_all(keep) {
    require(std::isfinite(seconds) && seconds > 0.0,
            "checkpoint_every: interval must be > 0 s, got ", seconds);
  }

  template <class Config>
  void operator()(const model<Config>& m) {
    (*this)(m, [](checkpoint_extras&) {});
  }

  /// As an observer that also saves the run's extras: `fill(extras)` is called only when a
  /// checkpoint is due, to put the observers' cursors of this moment.
  template <class Config, class Fill>
  void operator()(const model<Config>& m, Fill&& fill) {
    if (next_ < 0.0) next_ = (std::floor(m.time / interval + 1e-9) + 1.0) * interval;
    if (!due(m)) return;
    while (next_ <= m.time + 0.5 * m.time_step()) next_ += interval;
    std::filesystem::path path =
        folder / (keep_all ? stem + "_" + std::to_string(m.step_count) + ".bpcm" : stem + ".bpcm");
    checkpoint_extras extras;
    fill(extras);
    write_checkpoint(m, path, &extras);
    written.push_back(path);
  }
  /// Whether a checkpoint is due after this step (solve/observer.hpp): when the clock is within
  /// half a step of the mark (the clock is a sum of steps); the first call, which places the
  /// first mark after the clock it finds, always.
  template <class Config>
  bool due(const model<Config>& m) const {
    return next_ < 0.0 || m.time >= next_ - 0.5 * m.time_step();
  }

 private:
  double next_ = -1.0;
};

}  // namespace bpcm
