#pragma once
// Reordering of particles along a Morton (Z-order) curve, so that particles close in space are
// close in memory: neighbour and operator loops then touch fewer cache lines. Ids travel with
// their particles (identity is kept; only storage order changes).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "geometry/Box.hpp"
#include "particles/Particles.hpp"

namespace lpm {

// Interleaves the low bits of D cell coordinates: bit b of axis a goes to bit D b + a.
template <int D>
constexpr int morton_bits() {
  return D == 1 ? 32 : 64 / D;
}

template <int D>
std::uint64_t morton_code(const std::array<std::uint32_t, D>& cell) {
  constexpr int bits = morton_bits<D>();
  std::uint64_t code = 0;
  for (int b = 0; b < bits; ++b)
    for (int a = 0; a < D; ++a) code |= static_cast<std::uint64_t>((cell[a] >> b) & 1u) << (D * b + a);
  return code;
}

// Permutation (new index -> old index) sorting particles by the Morton code of their position
// in the box's bounding grid (positions outside are clamped); equal codes keep index order.
template <int D>
std::vector<std::size_t> morton_order(const std::vector<Vec<D>>& x, const Box<D>& box) {
  const double cells = std::ldexp(1.0, morton_bits<D>()) - 1.0;
  std::vector<std::uint64_t> code(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::array<std::uint32_t, D> cell{};
    for (int a = 0; a < D; ++a) {
      const double t = (x[i][a] - box.lo[a]) / (box.hi[a] - box.lo[a]);
      cell[a] = static_cast<std::uint32_t>(std::clamp(t, 0.0, 1.0) * cells);
    }
    code[i] = morton_code<D>(cell);
  }
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return code[a] < code[b]; });
  return order;
}

// Particles rearranged so that new particle k is old particle order[k].
template <int D>
void reorder(Particles<D>& p, const std::vector<std::size_t>& order) {
  auto permute = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = old[order[k]];
  };
  permute(p.x);
  permute(p.u);
  permute(p.V);
  permute(p.P);
  permute(p.m);
  permute(p.id);
  permute(p.material);
}

template <int D>
void reorder_morton(Particles<D>& p, const Box<D>& box) {
  reorder(p, morton_order(p.x, box));
}

}  // namespace lpm
