#pragma once
/// \file
/// OpenMP work sharing for the per-contact, per-particle, per-element and per-node loops. Only
/// loops whose iterations write disjoint data use it: each contact writes its own force slot and
/// each particle gathers its own contacts in a fixed order, so the results are bit-identical for
/// any number of threads (no atomics, no reductions whose order depends on the schedule). Without
/// OpenMP the loops run serially and the pragma disappears (no unknown-pragma warning).

#define BPCM_PRAGMA(x) _Pragma(#x)
#if defined(_OPENMP)
#include <omp.h>
/// A loop of `n` iterations shared between threads; small loops stay serial, since starting
/// a parallel region costs far more than a few hundred particles' work (and much more on an
/// oversubscribed machine).
#define BPCM_PARALLEL_FOR(n) \
  BPCM_PRAGMA(omp parallel for schedule(static) if ((n) >= ::bpcm::parallel_min_iterations))
/// The same with the iterations handed out one at a time (iterations of unequal cost).
#define BPCM_PARALLEL_FOR_DYNAMIC(n) \
  BPCM_PRAGMA(omp parallel for schedule(dynamic, 1) if ((n) >= ::bpcm::parallel_min_iterations))
#else
#define BPCM_PARALLEL_FOR(n)
#define BPCM_PARALLEL_FOR_DYNAMIC(n)
#endif

namespace bpcm {

/// Loops shorter than this run serially: below it the fork and join of a parallel region cost
/// more than they save, and on a loaded machine a short parallel loop can run many times slower
/// than a serial one. A run-time knob, so that a test can thread the loops of a small scene
/// (the results do not depend on it).
inline long parallel_min_iterations = 4096;

/// Threads the parallel loops will use (1 without OpenMP).
inline int parallel_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace bpcm
