#include "neighbors/CellList.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "geometry/Threads.hpp"

namespace lpm {
namespace {

template <int D>
struct Extent {
  Vec<D> lo;
  Vec<D> hi;
  double scale;  // magnitude of the coordinates involved, for search_slack
};

// Bounding box of the sources on open axes, the box itself on periodic ones: one pass over the
// points, each thread's range reduced alone and then together (min and max are exact, so any
// split gives the same box).
template <int D>
Extent<D> search_extent(std::span<const Vec<D>> sources, const Box<D>& box) {
  Extent<D> e{box.lo, box.hi, 0.0};
  if (!sources.empty()) {
    Vec<D> lo = sources[0], hi = sources[0];
    const auto n = static_cast<std::int64_t>(sources.size());
#pragma omp parallel if (n >= kMinParallelParticles)
    {
      Vec<D> l = sources[0], h = sources[0];
      const auto [first, last] = part_range(sources.size(), thread_index(), thread_count());
      for (std::size_t i = first; i < last; ++i) {
        l = l.cwiseMin(sources[i]);
        h = h.cwiseMax(sources[i]);
      }
#pragma omp critical(lpm_search_extent)
      {
        lo = lo.cwiseMin(l);
        hi = hi.cwiseMax(h);
      }
    }
    for (int k = 0; k < D; ++k) {
      if (box.periodic[k]) continue;
      e.lo[k] = lo[k];
      e.hi[k] = hi[k];
    }
  }
  e.scale = std::max(e.lo.cwiseAbs().maxCoeff(), e.hi.cwiseAbs().maxCoeff());
  return e;
}

// Cells along axis k when cells are at least `width` wide.
template <int D>
double cells_along_axis(const Extent<D>& e, const Box<D>& box, int k, double width) {
  const double length = e.hi[k] - e.lo[k];
  if (box.periodic[k]) return std::max(1.0, std::floor(length / width));
  return std::floor(length / width) + 1.0;
}

template <int D>
double count_cells(const Extent<D>& e, const Box<D>& box, double width) {
  double n = 1.0;
  for (int k = 0; k < D; ++k) n *= cells_along_axis(e, box, k, width);
  return n;
}

template <int D>
CellGrid<D> make_grid(const Extent<D>& e, const Box<D>& box, double width) {
  CellGrid<D> g;
  g.origin = e.lo;
  for (int k = 0; k < D; ++k) {
    const double n = cells_along_axis(e, box, k, width);
    g.cells_along[k] = static_cast<std::size_t>(n);
    g.cell_size[k] = box.periodic[k] ? (e.hi[k] - e.lo[k]) / n : width;
  }
  return g;
}

template <int D>
double min_cell_width(const Extent<D>& e, double radius) {
  return radius + search_slack(radius, e.scale);
}

}  // namespace

template <int D>
std::size_t CellGrid<D>::cell_count() const {
  std::size_t n = 1;
  for (auto c : cells_along) n *= c;
  return n;
}

template <int D>
double fine_cell_count(std::span<const Vec<D>> sources, const Box<D>& box, double radius) {
  check_search_radius(box, radius);
  const auto e = search_extent(sources, box);
  return count_cells(e, box, min_cell_width(e, radius));
}

template <int D>
void CellList<D>::build(std::span<const Vec<D>> sources, const Box<D>& box, double radius) {
  check_search_radius(box, radius);
  box_ = box;
  any_periodic_ = std::find(box.periodic.begin(), box.periodic.end(), true) != box.periodic.end();
  radius2_ = radius * radius;

  const auto e = search_extent(sources, box);
  const double max_cells = std::max(1.0, max_cells_per_point * static_cast<double>(sources.size()));
  // 3D: cells of half the radius, two on each side of the query's, so that the cells a query
  // scans (after the pruning in query) hold about 2.5 times the sphere's volume instead of 6.4
  // for 3^3 cells of the radius; the ball's search 14 % cheaper. In 1D and 2D the extra cells
  // cost more than they save (2D disk: 16 % more instructions), so cells stay one radius wide.
  const double full_width = min_cell_width(e, radius);
  double width = D == 3 ? 0.5 * full_width : full_width;
  // Too many (mostly empty) cells for the points: coarsen rather than exhaust memory.
  while (count_cells(e, box, width) > max_cells) width *= 1.5;
  reach_ = width >= full_width ? 1 : 2;
  prune_distance2_ = full_width * full_width;
  grid_ = make_grid(e, box, width);
  inverse_cell_size_ = grid_.cell_size.cwiseInverse();

  std::size_t stride = 1;
  for (int k = 0; k < D; ++k) {
    stride_[k] = stride;
    stride *= grid_.cells_along[k];
  }
  const std::size_t n_cells = stride;

  // Counting sort by cell; stable, so each cell keeps ascending source indices. With threads,
  // each counts and scatters its own contiguous range of sources, and its slots in a cell follow
  // those of the lower ranges: the same arrays as one thread lays out.
  const std::size_t n = sources.size();
  cell_of_.resize(n);
  sorted_position_.resize(n);
  sorted_index_.resize(n);
  const int threads = threads_for(n);
  thread_next_.assign(static_cast<std::size_t>(threads) * n_cells, 0);
  cell_start_.resize(n_cells + 1);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int t = thread_index();
    const auto [first, last] = part_range(n, t, thread_count());
    Index* next = thread_next_.data() + static_cast<std::size_t>(t) * n_cells;
    for (std::size_t i = first; i < last; ++i) {
      const auto c = cell_coordinate(sources[i]);
      std::size_t cell = 0;
      for (int k = 0; k < D; ++k) {
        const double top = static_cast<double>(grid_.cells_along[k] - 1);
        cell += static_cast<std::size_t>(std::clamp(c[k], 0.0, top)) * stride_[k];
      }
      cell_of_[i] = cell;
      ++next[cell];
    }
#pragma omp barrier
#pragma omp single
    {
      // Counts become each range's first slot in each cell.
      Index start = 0;
      for (std::size_t c = 0; c < n_cells; ++c) {
        cell_start_[c] = start;
        for (int u = 0; u < threads; ++u) {
          Index& slot = thread_next_[static_cast<std::size_t>(u) * n_cells + c];
          const Index count = slot;
          slot = start;
          start += count;
        }
      }
      cell_start_[n_cells] = start;
    }
    for (std::size_t i = first; i < last; ++i) {
      const Index slot = next[cell_of_[i]]++;
      sorted_position_[slot] = box.wrap(sources[i]);
      sorted_index_[slot] = static_cast<Index>(i);
    }
  }
}

// Floor of the cell coordinate along each axis (unclamped), periodic axes wrapped first.
template <int D>
std::array<double, D> CellList<D>::cell_coordinate(const Vec<D>& x) const {
  const Vec<D> xw = box_.wrap(x);
  std::array<double, D> c;
  for (int k = 0; k < D; ++k) c[k] = std::floor((xw[k] - grid_.origin[k]) * inverse_cell_size_[k]);
  return c;
}

template <int D>
int CellList<D>::cells_to_visit(const std::array<double, D>& c, const Vec<D>& q, int k, AxisCells& out) const {
  const auto n = static_cast<long long>(grid_.cells_along[k]);
  int count = 0;
  if (box_.periodic[k]) {
    // Not pruned: the minimum image makes every visited cell's points near q.
    if (n <= 2 * reach_ + 1) {
      for (long long m = 0; m < n; ++m) out.cell[count] = m, out.gap2[count++] = 0.0;
      return count;
    }
    const auto ck = static_cast<long long>(std::clamp(c[k], 0.0, static_cast<double>(n - 1)));
    for (long long m = ck - reach_; m <= ck + reach_; ++m) out.cell[count] = (m % n + n) % n, out.gap2[count++] = 0.0;
    return count;
  }
  // Clamping to [-reach, n - 1 + reach] first keeps far-away queries representable; it only
  // widens the scan. gap2: squared distance from q to the cell's slab along k.
  const auto ck = static_cast<long long>(std::clamp(c[k], static_cast<double>(-reach_), static_cast<double>(n - 1 + reach_)));
  // Cells a radius wide (reach 1) are never all beyond it: no gaps to compute then.
  for (long long m = std::max(0LL, ck - reach_); m <= std::min(n - 1, ck + reach_); ++m) {
    double gap = 0.0;
    if (reach_ > 1) {
      const double lo = grid_.origin[k] + static_cast<double>(m) * grid_.cell_size[k];
      gap = std::max({0.0, lo - q[k], q[k] - (lo + grid_.cell_size[k])});
    }
    out.cell[count] = m;
    out.gap2[count++] = gap * gap;
  }
  return count;
}

template <int D>
void CellList<D>::query(const Vec<D>& q, Index exclude, std::vector<Neighbor>& found) const {
  found.clear();
  visit(q, [&](Index j, double d2) {
    if (j != exclude) found.push_back({j, d2});
    return true;
  });
  std::sort(found.begin(), found.end());
}

#define LPM_INSTANTIATE_CELL_LIST(D)                                                            \
  template struct CellGrid<D>;                                                                  \
  template class CellList<D>;                                                                   \
  template double fine_cell_count<D>(std::span<const Vec<D>>, const Box<D>&, double);
LPM_INSTANTIATE_CELL_LIST(1)
LPM_INSTANTIATE_CELL_LIST(2)
LPM_INSTANTIATE_CELL_LIST(3)
#undef LPM_INSTANTIATE_CELL_LIST

}  // namespace lpm
