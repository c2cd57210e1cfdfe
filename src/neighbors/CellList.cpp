#include "neighbors/CellList.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {
namespace {

template <int D>
struct Extent {
  Vec<D> lo;
  Vec<D> hi;
  double scale;  // magnitude of the coordinates involved, for search_slack
};

// Bounding box of the sources on open axes, the box itself on periodic ones.
template <int D>
Extent<D> search_extent(std::span<const Vec<D>> sources, const Box<D>& box) {
  Extent<D> e{box.lo, box.hi, 0.0};
  for (int k = 0; k < D; ++k) {
    if (box.periodic[k] || sources.empty()) continue;
    e.lo[k] = e.hi[k] = sources[0][k];
    for (const auto& x : sources) {
      e.lo[k] = std::min(e.lo[k], x[k]);
      e.hi[k] = std::max(e.hi[k], x[k]);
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

  // Counting sort by cell; stable, so each cell keeps ascending source indices.
  cell_start_.assign(n_cells + 1, 0);
  cell_of_.resize(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const auto c = cell_coordinate(sources[i]);
    std::size_t cell = 0;
    for (int k = 0; k < D; ++k) {
      const double last = static_cast<double>(grid_.cells_along[k] - 1);
      cell += static_cast<std::size_t>(std::clamp(c[k], 0.0, last)) * stride_[k];
    }
    cell_of_[i] = cell;
    ++cell_start_[cell + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];

  sorted_position_.resize(sources.size());
  sorted_index_.resize(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const Index slot = cell_start_[cell_of_[i]]++;
    sorted_position_[slot] = box.wrap(sources[i]);
    sorted_index_[slot] = static_cast<Index>(i);
  }
  // The fill advanced each start to the next cell's start: shift back.
  for (std::size_t c = n_cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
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
