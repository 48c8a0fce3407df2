#pragma once
/// \file
/// OpenMP work sharing for the per-contact and per-particle loops of the DEM driver. Only loops
/// whose iterations write disjoint data use it: each contact writes its own force slot and each
/// particle gathers its own contacts in a fixed order, so the results are bit-identical for any
/// number of threads (no atomics, no reductions whose order depends on the schedule). Without
/// OpenMP the loops run serially and the pragma disappears (no unknown-pragma warning).

#if defined(_OPENMP)
#include <omp.h>
#define BPCM_PARALLEL_FOR _Pragma("omp parallel for schedule(static)")
#else
#define BPCM_PARALLEL_FOR
#endif

namespace bpcm {

/// Threads the parallel loops will use (1 without OpenMP).
inline int parallel_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace bpcm
