#pragma once
// Checkpoint and restart for the example programs that run a bpcm::model:
//
//   --checkpoint-every SECONDS  a checkpoint every SECONDS of simulated time, written atomically
//                               (write-then-rename, io/checkpoint.hpp) as
//                               <folder>/<program>_checkpoint_<step>.bpcm;
//   --restart FILE              the scene is built as usual, then FILE is restored into it and
//                               the run continues; --time stays the absolute end time.
//
// What the observers of a run need to continue their outputs (frame times, CSV lengths, bonds
// seen intact, ...) travels in the checkpoint's extras: each program puts its cursors through
// the `fill` callback of checkpoint_observer and reads them back from restore()'s result.

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

#include "bpcm/io/checkpoint.hpp"
#include "bpcm/observe/checkpoint_every.hpp"

namespace examples {

struct restart_options {
  double checkpoint_every = 0.0;  ///< seconds of simulated time between checkpoints; 0: none
  std::filesystem::path restart;  ///< the checkpoint to continue from; empty: a fresh run

  /// Declares --checkpoint-every and --restart on `c` (an examples::command_line, cli.hpp; a
  /// template so that headers which only run a model need not include the parser).
  template <class CommandLine>
  void add_to(CommandLine& c) {
    c.add_usage(" [--checkpoint-every SECONDS] [--restart FILE]");
    c.option("--checkpoint-every", [this, &c](const std::string& v) {
      checkpoint_every = c.positive("--checkpoint-every", v);
    });
    c.option("--restart", [this](const std::string& v) { restart = v; });
  }
  bool restarting() const { return !restart.empty(); }
};

/// A line on stdout that does not collide with an interactive progress line.
inline void announce(const std::string& text) {
#if __has_include(<unistd.h>)
  if (isatty(STDOUT_FILENO)) {
    std::printf("\r%s\033[K\n", text.c_str());
    std::fflush(stdout);
    return;
  }
#endif
  std::printf("%s\n", text.c_str());
  std::fflush(stdout);
}

/// With --restart: reads the checkpoint into `m` (a model of the same Config, built as usual)
/// and returns its extras. The checkpoint must lie before `t_end`.
template <class Model>
std::optional<bpcm::checkpoint_extras> restore(Model& m, const restart_options& r,
                                               const std::string& program, double t_end) {
  if (!r.restarting()) return std::nullopt;
  bpcm::checkpoint_extras extras;
  bpcm::read_checkpoint(m, r.restart, &extras);
  bpcm::require(m.time < t_end - 0.5 * m.time_step(), program, ": --restart ", r.restart.string(),
                " is at t = ", m.time, " s, not before --time ", t_end);
  char line[512];
  std::snprintf(line, sizeof line, "%s: restarted from %s at t = %.6g s, step %lld",
                program.c_str(), r.restart.string().c_str(), m.time,
                static_cast<long long>(m.step_count));
  announce(line);
  return extras;
}

/// An observer writing checkpoints every `r.checkpoint_every` seconds into `folder` (none when
/// the option is not given); `fill(extras)` puts the observers' cursors when one is due.
template <class Fill>
class checkpoint_observer {
 public:
  checkpoint_observer(const restart_options& r, const std::filesystem::path& folder,
                      const std::string& program, Fill fill)
      : fill_(std::move(fill)), program_(program) {
    if (r.checkpoint_every > 0.0) std::filesystem::create_directories(folder);
    if (r.checkpoint_every > 0.0)
      every_.emplace(r.checkpoint_every, folder, program + "_checkpoint", true);
  }
  /// Whether a checkpoint is due after this step (bpcm/solve/observer.hpp).
  template <class Model>
  bool due(const Model& m) const {
    return every_ && every_->due(m);
  }
  template <class Model>
  void operator()(const Model& m) {
    if (!every_) return;
    const std::size_t before = every_->written.size();
    (*every_)(m, fill_);
    if (every_->written.size() == before) return;
    char line[512];
    std::snprintf(line, sizeof line, "%s: checkpoint at t = %.6g s, step %lld: %s",
                  program_.c_str(), m.time, static_cast<long long>(m.step_count),
                  every_->written.back().string().c_str());
    announce(line);
  }

 private:
  std::optional<bpcm::checkpoint_every> every_;
  Fill fill_;
  std::string program_;
};

template <class Fill>
checkpoint_observer<Fill> checkpoints(const restart_options& r, const std::filesystem::path& folder,
                                      const std::string& program, Fill fill) {
  return checkpoint_observer<Fill>(r, folder, program, std::move(fill));
}

/// The next sample time of `bpcm::every(interval, f, start)` after a call at the model's present
/// time, as that observer computes it (the same additions, so the same bits): a restarted run
/// builds its samplers with this start and they keep the schedule of the run that stopped.
template <class Model>
double next_sample(const Model& m, double interval, double start) {
  const double reached = m.time + 0.5 * m.time_step();
  double next = start;
  while (next <= reached) next += interval;
  return next;
}

}  // namespace examples
