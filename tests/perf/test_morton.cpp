// Morton reordering: the Z-order of a 4 x 4 lattice, and a reordered set keeps every particle's
// state with its id.
#include <catch2/catch.hpp>

#include <algorithm>

#include "particles/Morton.hpp"

using namespace lpm;

TEST_CASE("Morton order of a 4 x 4 lattice is the Z curve", "[morton]") {
  Box<2> box;
  box.lo.setZero();
  box.hi.setOnes();
  Particles<2> p;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      p.push_back(Vec<2>{(i + 0.5) / 4, (j + 0.5) / 4}, Vec<2>{static_cast<double>(i), -static_cast<double>(j)}, 1.0 + i, 2.0 + j, 0.1 * (4 * j + i), 4 * j + i, j);
  const Particles<2> before = p;
  reorder_morton(p, box);
  // Z curve over (i, j): quadrants in the order (0,0) (1,0) (0,1) (1,1), recursively.
  const std::vector<std::int64_t> expected = {0, 1, 4, 5, 2, 3, 6, 7, 8, 9, 12, 13, 10, 11, 14, 15};
  CHECK(p.id == expected);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t old = static_cast<std::size_t>(p.id[k]);
    CHECK(p.x[k] == before.x[old]);
    CHECK(p.u[k] == before.u[old]);
    CHECK(p.V[k] == before.V[old]);
    CHECK(p.P[k] == before.P[old]);
    CHECK(p.m[k] == before.m[old]);
    CHECK(p.material[k] == before.material[old]);
  }
}

TEST_CASE("Morton order in 3D is a permutation that keeps near points near", "[morton]") {
  Box<3> box;
  box.lo.setZero();
  box.hi.setOnes();
  std::vector<Vec<3>> x;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) x.push_back(Vec<3>{(i + 0.5) / 8, (j + 0.5) / 8, (k + 0.5) / 8});
  auto order = morton_order(x, box);
  auto sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) REQUIRE(sorted[k] == k);
  // Each aligned 2 x 2 x 2 block is 8 consecutive entries; in lattice order a block spans 73.
  for (std::size_t b = 0; b < order.size(); b += 8) {
    const auto [lo, hi] = std::minmax_element(order.begin() + b, order.begin() + b + 8);
    CHECK(*hi - *lo == 73);
  }
}
