#pragma once
// Fixed-radius neighbour search by cell lists: sources are binned into uniform cells no smaller
// than the radius (counting sort into contiguous arrays), and a query scans the 3^D cells
// around its own. Suited to near-uniform distributions. Reusable: build() keeps its buffers,
// and query() allocates nothing once `found` has grown to the largest neighbourhood.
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
  struct CellRun {
    long long first, last;  // inclusive range of cell coordinates along one axis
  };
  std::array<double, D> cell_coordinate(const Vec<D>& x) const;
  // Runs of cells within one cell of coordinate c along axis k; returns how many (0 to 2).
  int runs_to_visit(const std::array<double, D>& c, int k, std::array<CellRun, 2>& runs) const;

  Box<D> box_;
  bool any_periodic_ = false;
  double radius2_ = 0.0;
  CellGrid<D> grid_;
  Vec<D> inverse_cell_size_ = Vec<D>::Ones();
  std::array<std::size_t, D> stride_{};
  std::vector<Index> cell_start_;  // sources of cell c: sorted_*[cell_start_[c] .. cell_start_[c+1])
  std::vector<Vec<D>> sorted_position_;  // wrapped on periodic axes, like the kd-tree's points
  std::vector<Index> sorted_index_;
  std::vector<std::size_t> cell_of_;  // scratch for build()
};

template <int D>
template <class Visit>
bool CellList<D>::visit(const Vec<D>& q, Visit&& visit) const {
  if (sorted_index_.empty()) return true;

  // Along axis 0 neighbouring cells are contiguous in the sorted arrays, so each run of cells
  // there is one scan; along the other axes the cells to visit are listed as offsets.
  const auto c = cell_coordinate(q);
  std::array<CellRun, 2> runs0;
  const int n_runs0 = runs_to_visit(c, 0, runs0);
  if (n_runs0 == 0) return true;
  std::array<std::array<std::size_t, 3>, D> offset;
  std::array<int, D> n_offset{};
  for (int k = 1; k < D; ++k) {
    std::array<CellRun, 2> runs;
    const int n_runs = runs_to_visit(c, k, runs);
    if (n_runs == 0) return true;
    for (int r = 0; r < n_runs; ++r) {
      for (long long m = runs[r].first; m <= runs[r].last; ++m) offset[k][n_offset[k]++] = m * stride_[k];
    }
  }

  const auto scan = [&](auto&& distance2) {
    std::array<int, D> m{};
    while (true) {
      std::size_t base = 0;
      for (int k = 1; k < D; ++k) base += offset[k][m[k]];
      for (int r = 0; r < n_runs0; ++r) {
        const Index end = cell_start_[base + runs0[r].last + 1];
        for (Index s = cell_start_[base + runs0[r].first]; s < end; ++s) {
          const double d2 = distance2(sorted_position_[s]);
          if (d2 <= radius2_ && !visit(sorted_index_[s], d2)) return false;
        }
      }
      int k = 1;
      for (; k < D; ++k) {
        if (++m[k] < n_offset[k]) break;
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
