#pragma once
// Fixed-radius neighbour search by cell lists: sources are binned into uniform cells (counting
// sort into contiguous arrays) of the radius in 1D and 2D and half of it in 3D (larger when that
// would make too many cells), and a query scans the cells within reach of its own, skipping
// those whose distance exceeds the radius. Suited to near-uniform distributions. Reusable:
// build() keeps its buffers, and query() allocates nothing once `found` has grown to the
// largest neighbourhood.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "geometry/Box.hpp"
#include "geometry/Vec.hpp"
#include "neighbors/Neighbor.hpp"

namespace lpm {

// A grid of cells never has more than this many cells per source point (at least one cell);
// beyond it the cells are enlarged, and the automatic choice prefers the kd-tree.
inline constexpr double max_cells_per_point = 8.0;

template <int D>
struct CellGrid {
  Vec<D> origin = Vec<D>::Zero();
  Vec<D> cell_size = Vec<D>::Ones();
  std::array<std::size_t, D> cells_along{};

  std::size_t cell_count() const;
};

// Number of cells a cell list needs for these sources with cells of at least `radius`, before
// any enlargement: periodic axes split the box, other axes cover the sources' bounding box.
// A double, so that it cannot overflow.
template <int D>
double fine_cell_count(std::span<const Vec<D>> sources, const Box<D>& box, double radius);

template <int D>
class CellList {
 public:
  // Throws std::invalid_argument for an invalid radius (see check_search_radius).
  void build(std::span<const Vec<D>> sources, const Box<D>& box, double radius);

  // Replaces `found` with the sources within radius of q (distance <= radius, minimum image on
  // periodic axes), sorted by ascending distance then index; source `exclude` is skipped
  // (pass -1 to keep all).
  void query(const Vec<D>& q, Index exclude, std::vector<Neighbor>& found) const;

  // Calls visit(j, distance2) for each source j within radius of q (the same test as query), in
  // cell order, until visit returns false. Returns false when visit stopped it. For tests that
  // need no sorted list (does any source within radius satisfy ...?); allocates nothing.
  template <class Visit>
  bool visit(const Vec<D>& q, Visit&& visit) const;

  const CellGrid<D>& grid() const { return grid_; }
  // Source indices in cell order: consecutive entries are close in space, so visiting points
  // in this order keeps the search's memory accesses local.
  const std::vector<Index>& cell_order() const { return sorted_index_; }

 private:
  // The cells a query visits along one axis (at most 2 reach + 1) and the squared distance
  // from the query to each one's slab (0 on periodic axes).
  struct AxisCells {
    std::array<long long, 5> cell;
    std::array<double, 5> gap2;
  };
  std::array<double, D> cell_coordinate(const Vec<D>& x) const;
  // The cells within reach of coordinate c along axis k (and their gaps to q); returns how many.
  int cells_to_visit(const std::array<double, D>& c, const Vec<D>& q, int k, AxisCells& out) const;

  Box<D> box_;
  bool any_periodic_ = false;
  double radius2_ = 0.0;
  int reach_ = 1;                 // cells visited on each side of the query's, per axis
  double prune_distance2_ = 0.0;  // (radius + search slack)^2: cells farther are skipped
  CellGrid<D> grid_;
  Vec<D> inverse_cell_size_ = Vec<D>::Ones();
  std::array<std::size_t, D> stride_{};
  std::vector<Index> cell_start_;  // sources of cell c: sorted_*[cell_start_[c] .. cell_start_[c+1])
  std::vector<Vec<D>> sorted_position_;  // wrapped on periodic axes, like the kd-tree's points
  std::vector<Index> sorted_index_;
  std::vector<std::size_t> cell_of_;  // scratch for build()
  std::vector<Index> thread_next_;    // scratch for build(): each thread range's next slot per cell
};

template <int D>
template <class Visit>
bool CellList<D>::visit(const Vec<D>& q, Visit&& visit) const {
  if (sorted_index_.empty()) return true;

  // Cells within reach along each axis; a combination whose slab gaps already exceed the
  // radius (plus the search slack) cannot hold a neighbour and is skipped. Along axis 0
  // neighbouring cells are contiguous in the sorted arrays, so each run of them is one scan.
  const auto c = cell_coordinate(q);
  std::array<AxisCells, D> axes;
  std::array<int, D> count;
  for (int k = 0; k < D; ++k) {
    count[k] = cells_to_visit(c, q, k, axes[k]);
    if (count[k] == 0) return true;
  }
  struct Run {
    long long first, last;
  };
  // Runs of consecutive axis-0 cells among the visited ones that `keep` selects.
  auto runs_of = [&](auto&& keep, std::array<Run, 5>& runs) {
    int n = 0;
    for (int r = 0; r < count[0]; ++r) {
      if (!keep(r)) continue;
      const long long cell = axes[0].cell[r];
      if (n > 0 && cell == runs[n - 1].last + 1) {
        runs[n - 1].last = cell;
      } else {
        runs[n++] = {cell, cell};
      }
    }
    return n;
  };
  std::array<Run, 5> all_runs, runs;
  const int n_all_runs = runs_of([](int) { return true; }, all_runs);

  const auto scan = [&](auto&& distance2) {
    std::array<int, D> m{};
    while (true) {
      std::size_t base = 0;
      double gap2 = 0.0;
      for (int k = 1; k < D; ++k) {
        base += static_cast<std::size_t>(axes[k].cell[m[k]]) * stride_[k];
        gap2 += axes[k].gap2[m[k]];
      }
      if (gap2 <= prune_distance2_) {
        // Cells a radius wide (reach 1) are never beyond it: every visited cell is scanned.
        const int n_runs =
            reach_ == 1 ? n_all_runs : runs_of([&](int r) { return gap2 + axes[0].gap2[r] <= prune_distance2_; }, runs);
        const std::array<Run, 5>& use = reach_ == 1 ? all_runs : runs;
        for (int r = 0; r < n_runs; ++r) {
          const Index end = cell_start_[base + use[r].last + 1];
          for (Index s = cell_start_[base + use[r].first]; s < end; ++s) {
            const double d2 = distance2(sorted_position_[s]);
            if (d2 <= radius2_ && !visit(sorted_index_[s], d2)) return false;
          }
        }
      }
      int k = 1;
      for (; k < D; ++k) {
        if (++m[k] < count[k]) break;
        m[k] = 0;
      }
      if (k >= D) return true;
    }
  };
  if (any_periodic_) return scan([&](const Vec<D>& x) { return squared_distance(box_, q, x); });
  // The same value as squared_distance without periodic axes, without testing each axis.
  return scan([&](const Vec<D>& x) {
    const Vec<D> d = x - q;
    return d.squaredNorm();
  });
}

}  // namespace lpm
