#include "neighbors/KdTree.hpp"

#include <algorithm>
#include <array>
#include <nanoflann.hpp>

namespace lpm {
namespace {

template <int D>
struct PointCloud {
  const std::vector<Vec<D>>& points;

  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::uint32_t i, std::size_t k) const { return points[i][k]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};

template <int D>
using NanoflannTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud<D>, double, std::uint32_t>,
                                        PointCloud<D>, D, std::uint32_t>;

// Measured on the benchmark (2D/3D, ~20 neighbours): 16 beats nanoflann's default of 10.
constexpr std::size_t leaf_size = 16;

}  // namespace

template <int D>
struct KdTree<D>::Tree {
  Box<D> box;
  double radius = 0.0;
  double scale = 0.0;  // largest coordinate magnitude: the search radius's slack (nanoflann keeps only distance2 < its radius)
  std::vector<Vec<D>> points;  // sources, wrapped into the box on periodic axes
  PointCloud<D> cloud{points};
  NanoflannTree<D> index{D, cloud,
                         nanoflann::KDTreeSingleIndexAdaptorParams(
                             leaf_size, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)};
};

template <int D>
KdTree<D>::KdTree() : tree_(std::make_unique<Tree>()) {}
template <int D>
KdTree<D>::~KdTree() = default;
template <int D>
KdTree<D>::KdTree(KdTree&&) noexcept = default;
template <int D>
KdTree<D>& KdTree<D>::operator=(KdTree&&) noexcept = default;

template <int D>
void KdTree<D>::build(std::span<const Vec<D>> sources, const Box<D>& box, double radius) {
  check_search_radius(box, radius);
  Tree& t = *tree_;
  t.box = box;
  t.points.resize(sources.size());
  double scale = std::max(box.lo.cwiseAbs().maxCoeff(), box.hi.cwiseAbs().maxCoeff());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    t.points[i] = box.wrap(sources[i]);
    scale = std::max(scale, t.points[i].cwiseAbs().maxCoeff());
  }
  t.radius = radius;
  t.scale = scale;
  if (!t.points.empty()) t.index.buildIndex();
}

template <int D>
void KdTree<D>::query(const Vec<D>& q, Index exclude, std::vector<Neighbor>& found,
                      std::vector<std::pair<std::uint32_t, double>>& scratch) const {
  query(q, tree_->radius, exclude, found, scratch);
}

template <int D>
void KdTree<D>::query(const Vec<D>& q, double radius, Index exclude, std::vector<Neighbor>& found,
                      std::vector<std::pair<std::uint32_t, double>>& scratch) const {
  query_unordered(q, radius, exclude, found, scratch);
  std::sort(found.begin(), found.end());
  // With the slack a source can be reached from two images when radius is close to L/2.
  found.erase(std::unique(found.begin(), found.end(),
                          [](const Neighbor& a, const Neighbor& b) { return a.index == b.index; }),
              found.end());
}

template <int D>
void KdTree<D>::query_unordered(const Vec<D>& q, double radius, Index exclude, std::vector<Neighbor>& found,
                                std::vector<std::pair<std::uint32_t, double>>& scratch) const {
  found.clear();
  const Tree& t = *tree_;
  if (t.points.empty()) return;
  const double radius2 = radius * radius;
  const double search_radius = radius + search_slack(radius, t.scale);

  // Shifts of the query along each axis: none, and one box length across each periodic face
  // that the search sphere reaches.
  const Vec<D> qw = t.box.wrap(q);
  std::array<std::array<double, 3>, D> shift;
  std::array<int, D> n_shift;
  for (int k = 0; k < D; ++k) {
    shift[k][0] = 0.0;
    n_shift[k] = 1;
    if (t.box.periodic[k]) {
      const double L = t.box.hi[k] - t.box.lo[k];
      if (qw[k] - t.box.lo[k] <= search_radius) shift[k][n_shift[k]++] = L;
      if (t.box.hi[k] - qw[k] <= search_radius) shift[k][n_shift[k]++] = -L;
    }
  }

  const double search_radius2 = search_radius * search_radius;
  const nanoflann::SearchParams unsorted(0, 0.0f, false);
  std::array<int, D> m{};
  while (true) {
    Vec<D> image = qw;
    for (int k = 0; k < D; ++k) image[k] += shift[k][m[k]];
    t.index.radiusSearch(image.data(), search_radius2, scratch, unsorted);
    for (const auto& [j, ignored] : scratch) {
      // The exact test is the cell list's, on the unshifted query: identical lists.
      const double d2 = squared_distance(t.box, q, t.points[j]);
      if (d2 <= radius2 && static_cast<Index>(j) != exclude) found.push_back({static_cast<Index>(j), d2});
    }
    int k = 0;
    for (; k < D; ++k) {
      if (++m[k] < n_shift[k]) break;
      m[k] = 0;
    }
    if (k == D) break;
  }
}

template class KdTree<1>;
template class KdTree<2>;
template class KdTree<3>;

}  // namespace lpm
