#pragma once
// Compressed neighbour lists: neighbours of query i are indices[offsets[i] .. offsets[i+1]),
// sorted by ascending distance (ties by index), self excluded. Indices refer to the source
// point set the search was built on (fluid particles, possibly followed by ghosts).
#include <algorithm>
#include <span>
#include <vector>

#include "geometry/Threads.hpp"
#include "geometry/Vec.hpp"

namespace lpm {

struct NeighborList {
  std::vector<Index> offsets{0};
  std::vector<Index> indices;

  std::size_t size() const { return offsets.size() - 1; }
  std::span<const Index> of(std::size_t i) const {
    return {indices.data() + offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i])};
  }
};

// Storage of fill_rows, reused between calls.
struct RowBuildScratch {
  std::vector<PerThread<std::vector<Index>>> indices;  // one per thread: its rows, back to back
  std::vector<Index> start, count;          // per row: where in its thread's indices, how many
};

// Frees the storage of a list or scratch (the next build allocates afresh), for buffers that
// would otherwise stay resident between steps.
inline void release(NeighborList& list) { list = NeighborList{}; }
inline void release(RowBuildScratch& s) { s = RowBuildScratch{}; }

// Rebuilds `list` with rows 0..n-1, row(i, thread, out) appending row i's indices to out. With
// `threads` > 1 each thread computes the rows of a contiguous range of `visit` (a permutation of
// 0..n-1; empty: in index order) and then copies them into place, so the list does not depend on
// the thread count.
template <class Row>
void fill_rows(std::size_t n, std::span<const Index> visit, int threads, Row&& row, NeighborList& list,
               RowBuildScratch& s) {
  s.start.resize(n);
  s.count.resize(n);
  list.offsets.resize(n + 1);
  list.offsets[0] = 0;
  if (s.indices.size() < static_cast<std::size_t>(threads)) s.indices.resize(threads);
#pragma omp parallel num_threads(threads)
  {
    const int t = thread_index();
    const auto [first, last] = part_range(n, t, thread_count());
    std::vector<Index>& out = s.indices[t].value;
    out.clear();
    for (std::size_t k = first; k < last; ++k) {
      const std::size_t i = visit.empty() ? k : static_cast<std::size_t>(visit[k]);
      s.start[i] = static_cast<Index>(out.size());
      row(i, t, out);
      s.count[i] = static_cast<Index>(out.size()) - s.start[i];
    }
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t i = 0; i < n; ++i) list.offsets[i + 1] = list.offsets[i] + s.count[i];
      list.indices.resize(static_cast<std::size_t>(list.offsets[n]));
    }
    for (std::size_t k = first; k < last; ++k) {
      const std::size_t i = visit.empty() ? k : static_cast<std::size_t>(visit[k]);
      std::copy_n(out.begin() + s.start[i], s.count[i], list.indices.begin() + list.offsets[i]);
    }
  }
}

}  // namespace lpm
