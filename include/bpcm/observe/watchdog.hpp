#pragma once
/// \file
/// A watchdog observer for model::run_until: after every step it checks that every block node
/// and particle has a finite position and velocity, every particle a finite angular velocity,
/// every live element a finite stress, and that no free speed exceeds `max_speed`. The first
/// violation stops the run with a bpcm::error naming the entity, the value, the step and the
/// time, so that an explicit run that has gone unstable (a step above the stable limit, a bad
/// material) does not go on writing nonsense for hours.
///
/// With `keep_every` > 0 the watchdog holds the checkpoint of the last good state (taken every
/// `keep_every` steps, in memory) and, when it trips, writes it to `last_good` before throwing:
/// restoring it (io/checkpoint.hpp) gives the last good frame to look at or to restart from with
/// a smaller step.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/io/checkpoint.hpp"

namespace bpcm {

struct watchdog {
  double max_speed = std::numeric_limits<double>::infinity();  ///< m/s; runaway above this
  int keep_every = 0;                 ///< steps between in-memory checkpoints (0: none)
  std::filesystem::path last_good{};  ///< where the last good checkpoint goes when tripped

  watchdog() = default;
  explicit watchdog(double speed_limit, int keep = 0, std::filesystem::path dump = {})
      : max_speed(speed_limit), keep_every(keep), last_good(std::move(dump)) {
    require(speed_limit > 0.0, "watchdog: the speed limit must be > 0 m/s, got ", speed_limit);
    require(keep >= 0, "watchdog: keep_every must be >= 0 steps, got ", keep);
    require(keep == 0 || !last_good.empty(),
            "watchdog: keep_every > 0 needs a path for the last good checkpoint");
  }

  /// Step count of the checkpoint held in memory (-1: none yet).
  long long kept_step() const { return kept_step_; }

  template <class Config>
  void operator()(const model<Config>& m) {
    constexpr int D = model<Config>::D;
    const auto& n = m.blocks.nodes;
    for (index i = 0; i < n.size(); ++i) {
      check_vector(m, "block node", i, "position", n.x[i]);
      check_vector(m, "block node", i, "velocity", n.v[i]);
      check_speed(m, "block node", i, n.v[i].norm());
    }
    const auto& p = m.particles;
    for (index i = 0; i < p.size(); ++i) {
      check_vector(m, "particle", i, "centre", p.x[i]);
      check_vector(m, "particle", i, "velocity", p.v[i]);
      if constexpr (D == 2) {
        if (!std::isfinite(p.w[i]))
          trip(m, "particle ", i, " has a non-finite angular velocity ", p.w[i]);
      } else {
        check_vector(m, "particle", i, "angular velocity", p.w[i]);
      }
      check_speed(m, "particle", i, p.v[i].norm());
    }
    const auto& e = m.blocks.elements;
    for (index k = 0; k < e.size(); ++k)
      if (e.alive[k] && !e.stress[k].allFinite())
        trip(m, "element ", k, " has a non-finite stress (", e.stress[k].transpose(), ")");
    if (keep_every > 0 && (kept_step_ < 0 || m.step_count - kept_step_ >= keep_every)) {
      kept_ = checkpoint_bytes(m);
      kept_step_ = m.step_count;
    }
  }

 private:
  template <class M, class V>
  void check_vector(const M& m, const char* entity, index i, const char* what, const V& v) {
    if (!v.allFinite())
      trip(m, entity, " ", i, " has a non-finite ", what, " (", v.transpose(), ")");
  }
  template <class M>
  void check_speed(const M& m, const char* entity, index i, double speed) {
    if (speed > max_speed)
      trip(m, entity, " ", i, " runs away: speed ", speed, " m/s exceeds the watchdog limit ",
           max_speed, " m/s");
  }
  template <class M, class... Parts>
  [[noreturn]] void trip(const M& m, Parts&&... parts) {
    std::string saved;
    if (!kept_.empty()) {
      std::filesystem::path tmp = last_good;
      tmp += ".tmp";
      {
        std::ofstream out(tmp, std::ios::binary);
        out.write(reinterpret_cast<const char*>(kept_.data()),
                  static_cast<std::streamsize>(kept_.size()));
      }
      std::error_code ec;
      std::filesystem::rename(tmp, last_good, ec);
      saved = ec ? "; writing the last good checkpoint failed: " + ec.message()
                 : "; last good state (step " + std::to_string(kept_step_) + ") written to " +
                       last_good.string();
    }
    fail("watchdog: ", std::forward<Parts>(parts)..., " at step ", m.step_count, ", t = ", m.time,
         " s", saved);
  }

  std::vector<unsigned char> kept_;
  long long kept_step_ = -1;
};

}  // namespace bpcm
