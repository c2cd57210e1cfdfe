#pragma once
// Fixed-radius neighbour search by cell lists: sources are binned into uniform cells (counting
// sort into contiguous arrays) of the radius in 1D and 2D and half of it in 3D (larger when that
// would make too many cells), and a query scans the cells within reach of its own, skipping
// those whose distance exceeds the radius. Suited to near-uniform distributions. Reusable: build() keeps its buffers,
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
  // Runs of cells within one cell of coordinate c along axis k; returns how many (0 to 2).
  int cells_to_visit(const std::array<double, D>& c, const Vec<D>& q, int k, AxisCells& out) const;

  Box<D> box_;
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
};

}  // namespace lpm
