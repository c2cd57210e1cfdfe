#pragma once
// Compressed neighbour lists: neighbours of query i are indices[offsets[i] .. offsets[i+1]),
// sorted by ascending distance (ties by index), self excluded. Indices refer to the source
// point set the search was built on (fluid particles, possibly followed by ghosts).
#include <span>
#include <vector>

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

}  // namespace lpm
