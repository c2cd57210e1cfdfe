#pragma once
// Loops over particles split into one contiguous range per OpenMP thread (a single range
// without OpenMP). Callers keep results independent of the split: every particle writes only
// its own outputs, and reductions are min/max or integer counts, never floating-point sums.
#include <cstddef>
#include <cstdint>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lpm {

// Threads of the enclosing parallel region, and this thread's index in it.
inline int thread_count() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// A thread's own scratch on its own cache lines, for vectors indexed by thread: elements that
// share a line are written by two threads at once (a push_back writes its vector's end pointer),
// which made the pair lists' row loops as slow on two threads as on one.
template <class T>
struct alignas(64) PerThread {
  T value;
};

// Threads a parallel region started here would get.
inline int max_threads() {
#ifdef _OPENMP
  return omp_in_parallel() ? 1 : omp_get_max_threads();
#else
  return 1;
#endif
}

// Light loops over fewer particles than this run serially (`if` clause): the start-up and
// barrier of a parallel region cost more than they save. Heavy loops (operator fits) give each
// thread at least kMinParticlesPerThread particles.
constexpr std::int64_t kMinParallelParticles = 2048;
constexpr std::size_t kMinParticlesPerThread = 256;

// Threads for a heavy loop over n particles.
inline int threads_for(std::size_t n) {
  const std::size_t by_work = n / kMinParticlesPerThread;
  const int most = max_threads();
  return by_work < 1 ? 1 : by_work < static_cast<std::size_t>(most) ? static_cast<int>(by_work) : most;
}

// Range `part` of n items cut into `parts` nearly equal contiguous ranges.
inline std::pair<std::size_t, std::size_t> part_range(std::size_t n, int part, int parts) {
  const std::size_t p = static_cast<std::size_t>(parts), k = static_cast<std::size_t>(part);
  return {n * k / p, n * (k + 1) / p};
}

}  // namespace lpm
