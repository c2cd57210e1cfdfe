#pragma once
// Fixed-radius neighbour search by a kd-tree (nanoflann), for strongly non-uniform
// distributions where uniform cells would be mostly empty. Periodic axes are handled by also
// querying the images of the query point shifted by a box length across each periodic face it
// is within radius of. Same contract as CellList: identical lists for identical inputs.
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "geometry/Box.hpp"
#include "geometry/Vec.hpp"
#include "neighbors/Neighbor.hpp"

namespace lpm {

template <int D>
class KdTree {
 public:
  KdTree();
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  // Throws std::invalid_argument for an invalid radius (see check_search_radius).
  void build(std::span<const Vec<D>> sources, const Box<D>& box, double radius);

  // Replaces `found` with the sources within radius of q (distance <= radius, minimum image on
  // periodic axes), sorted by ascending distance then index; source `exclude` is skipped
  // (pass -1 to keep all). `scratch` holds nanoflann's raw candidates between calls.
  void query(const Vec<D>& q, Index exclude, std::vector<Neighbor>& found,
             std::vector<std::pair<std::uint32_t, double>>& scratch) const;
  // The same within `radius` instead of the build radius (radius <= the build radius).
  void query(const Vec<D>& q, double radius, Index exclude, std::vector<Neighbor>& found,
             std::vector<std::pair<std::uint32_t, double>>& scratch) const;
  // The same in no particular order, a source possibly twice (reached from two periodic images
  // when radius is close to half the box): for callers that sort by index themselves.
  void query_unordered(const Vec<D>& q, double radius, Index exclude, std::vector<Neighbor>& found,
                       std::vector<std::pair<std::uint32_t, double>>& scratch) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace lpm
