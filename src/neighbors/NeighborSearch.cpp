#include "neighbors/NeighborSearch.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "neighbors/CellList.hpp"
#include "neighbors/KdTree.hpp"

namespace lpm {
namespace {

// Runs query_into(i, found) for every query i in `order` (a permutation keeping consecutive
// queries close in space, for cache locality), then lays the lists out in query order.
template <class QueryInto>
NeighborList gather_in_order(const std::vector<Index>& order, QueryInto&& query_into) {
  const std::size_t n = order.size();
  std::vector<Index> found_indices;
  std::vector<Index> start(n), count(n);
  std::vector<Neighbor> found;
  for (const Index i : order) {
    query_into(i, found);
    start[i] = static_cast<Index>(found_indices.size());
    count[i] = static_cast<Index>(found.size());
    for (const auto& f : found) found_indices.push_back(f.index);
  }
  NeighborList list;
  list.offsets.reserve(n + 1);
  for (std::size_t i = 0; i < n; ++i) list.offsets.push_back(list.offsets.back() + count[i]);
  list.indices.resize(found_indices.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::copy_n(found_indices.begin() + start[i], count[i], list.indices.begin() + list.offsets[i]);
  }
  return list;
}

}  // namespace

const char* search_method_name(SearchMethod method) {
  switch (method) {
    case SearchMethod::CellList: return "cell_list";
    case SearchMethod::KdTree: return "kd_tree";
    case SearchMethod::Automatic: return "automatic";
  }
  throw std::invalid_argument("unknown search method");
}

SearchMethod search_method_from_name(std::string_view name) {
  for (auto m : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    if (name == search_method_name(m)) return m;
  }
  throw std::invalid_argument("unknown neighbour search method '" + std::string(name) +
                              "' (expected cell_list, kd_tree or automatic)");
}

template <int D>
SearchMethod choose_search_method(std::span<const Vec<D>> points, const Box<D>& box, double radius) {
  const double cells = fine_cell_count(points, box, radius);
  const double max_cells = std::max(1.0, max_cells_per_point * static_cast<double>(points.size()));
  return cells > max_cells ? SearchMethod::KdTree : SearchMethod::CellList;
}

template <int D>
NeighborList find_neighbors(std::span<const Vec<D>> sources, std::span<const Vec<D>> queries,
                            const Box<D>& box, double radius, SearchMethod method,
                            bool queries_are_sources) {
  if (queries_are_sources && queries.size() > sources.size()) {
    throw std::invalid_argument("find_neighbors: queries_are_sources with more queries (" +
                                std::to_string(queries.size()) + ") than sources (" +
                                std::to_string(sources.size()) + ")");
  }
  if (method == SearchMethod::Automatic) method = choose_search_method(sources, box, radius);

  const auto exclude = [&](Index i) { return queries_are_sources ? i : Index{-1}; };
  // Queries are visited in the cell order of a cell list over the queries themselves.
  CellList<D> query_cells;
  query_cells.build(queries, box, radius);
  if (method == SearchMethod::CellList) {
    const bool same_points = queries.data() == sources.data() && queries.size() == sources.size();
    CellList<D> source_cells;
    if (!same_points) source_cells.build(sources, box, radius);
    const CellList<D>& cells = same_points ? query_cells : source_cells;
    return gather_in_order(query_cells.cell_order(), [&](Index i, std::vector<Neighbor>& found) {
      cells.query(queries[i], exclude(i), found);
    });
  }
  KdTree<D> tree;
  tree.build(sources, box, radius);
  std::vector<std::pair<std::uint32_t, double>> scratch;
  return gather_in_order(query_cells.cell_order(), [&](Index i, std::vector<Neighbor>& found) {
    tree.query(queries[i], exclude(i), found, scratch);
  });
}

template <int D>
NeighborList find_neighbors(std::span<const Vec<D>> points, const Box<D>& box, double radius,
                            SearchMethod method) {
  return find_neighbors<D>(points, points, box, radius, method, true);
}

#define LPM_INSTANTIATE_NEIGHBOR_SEARCH(D)                                                        \
  template SearchMethod choose_search_method<D>(std::span<const Vec<D>>, const Box<D>&, double); \
  template NeighborList find_neighbors<D>(std::span<const Vec<D>>, std::span<const Vec<D>>,      \
                                          const Box<D>&, double, SearchMethod, bool);            \
  template NeighborList find_neighbors<D>(std::span<const Vec<D>>, const Box<D>&, double, SearchMethod);
LPM_INSTANTIATE_NEIGHBOR_SEARCH(1)
LPM_INSTANTIATE_NEIGHBOR_SEARCH(2)
LPM_INSTANTIATE_NEIGHBOR_SEARCH(3)
#undef LPM_INSTANTIATE_NEIGHBOR_SEARCH

}  // namespace lpm
