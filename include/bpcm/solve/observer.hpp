#pragma once
/// \file
/// When an observer of `run_until(t, observers...)` reads the model. On one rank an observer is
/// called after every step. A decomposed run (mpi/distributed_model.hpp) must gather the whole
/// model from its ranks before an observer can read it, so it asks every observer first whether
/// it will read the model after this step, `observer_due(o, m)`, and gathers only when one will.
///
/// An observer says so with a member `due(m)`; one without it is due after every step. `due`
/// may read only what every rank of a decomposed run holds alike: the clock (`m.time`,
/// `m.time_step()`, `m.step_count`), the replacement records (`m.replacements`) and the count of
/// step estimates (`m.step_estimates()`), besides the observer's own state (or a wall clock, as
/// rank 0 decides for all ranks). An observer that is not due may still be called (one rank
/// calls every observer after every step, a decomposed run all of them on a step where one is
/// due), so its call must do nothing wrong when not due.
///
/// An observer that reads only what every rank holds alike, and not the particles (the clock, the
/// time step and its report, the replacement records), says so with
/// `static constexpr bool whole_model = false`: a decomposed run calls it after every step with
/// rank 0's part of the model, and gathers nothing for it.

#include <concepts>

namespace bpcm {

/// Whether observer `o` reads the model `m` after this step: `o.due(m)`, or true where `o` has no
/// member `due`.
template <class Observer, class Model>
bool observer_due(const Observer& o, const Model& m) {
  if constexpr (requires {
                  { o.due(m) } -> std::convertible_to<bool>;
                }) {
    return o.due(m);
  } else {
    return true;
  }
}

/// Whether observer type `Observer` reads the whole model (true unless it declares
/// `static constexpr bool whole_model = false`).
template <class Observer>
inline constexpr bool needs_whole_model = !requires {
  requires !Observer::whole_model;
};

}  // namespace bpcm
