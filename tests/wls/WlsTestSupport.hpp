#pragma once
// Test-only point sets, brute-force candidate lists, polynomials and a smooth field for the WLS
// tests. The production lattice and neighbour code live elsewhere; these are deliberately naive.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "geometry/Box.hpp"
#include "geometry/Vec.hpp"
#include "neighbors/NeighborList.hpp"
#include "wls/Operators.hpp"

namespace lpm::test {

enum class LatticeKind { uniform, hexagonal, perturbed };

// Lattice sites (unit spacing) with |site|_inf <= m: square/cubic, or triangular (2D) / hcp (3D)
// for hexagonal (1D: uniform).
template <int D>
std::vector<Vec<D>> sites(LatticeKind kind, int m) {
  std::vector<Vec<D>> out;
  const int w = kind == LatticeKind::hexagonal ? 2 * m : m;
  std::array<int, 3> lo{-w, D > 1 ? -w : 0, D > 2 ? -w : 0}, hi{w, D > 1 ? w : 0, D > 2 ? w : 0};
  for (int i = lo[0]; i <= hi[0]; ++i)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int k = lo[2]; k <= hi[2]; ++k) {
        Vec<D> s;
        const int idx[3] = {i, j, k};
        if (kind != LatticeKind::hexagonal || D == 1) {
          for (int a = 0; a < D; ++a) s[a] = idx[a];
        } else {
          const int layer = ((k % 2) + 2) % 2;
          s[0] = i + 0.5 * j + 0.5 * layer;
          s[1] = std::sqrt(3.0) / 2.0 * j + std::sqrt(3.0) / 6.0 * layer;
          if constexpr (D == 3) s[2] = std::sqrt(2.0 / 3.0) * k;
        }
        if (s.cwiseAbs().maxCoeff() <= m + 1e-9) out.push_back(s);
      }
  return out;
}

// Points x0 + h (site + delta), delta uniform in [-amp, amp]^D drawn in site order from a fixed
// seed: the same site gets the same delta at every h, so refinement keeps the geometry similar.
// Sorted by distance from x0 so the first points are the central ones (the test queries).
template <int D>
std::vector<Vec<D>> patch(LatticeKind kind, int m, double h, const Vec<D>& x0, double amp = 0.3,
                          unsigned seed = 12345) {
  auto s = sites<D>(kind == LatticeKind::perturbed ? LatticeKind::uniform : kind, m);
  if (kind == LatticeKind::perturbed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-amp, amp);
    for (auto& p : s)
      for (int a = 0; a < D; ++a) p[a] += u(rng);
  }
  std::stable_sort(s.begin(), s.end(), [](const Vec<D>& a, const Vec<D>& b) { return a.norm() < b.norm(); });
  for (auto& p : s) p = x0 + h * p;
  return s;
}

// Candidates of the first n_queries points: all others within radius, by distance then index.
template <int D>
NeighborList brute_force_neighbors(const std::vector<Vec<D>>& x, std::size_t n_queries, double radius,
                                   const Box<D>& box = Box<D>{}) {
  NeighborList nl;
  std::vector<std::pair<double, Index>> found;
  for (std::size_t i = 0; i < n_queries; ++i) {
    found.clear();
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (j == i) continue;
      const double r = box.displacement(x[i], x[j]).norm();
      if (r <= radius) found.push_back({r, static_cast<Index>(j)});
    }
    std::sort(found.begin(), found.end());
    for (const auto& [r, j] : found) nl.indices.push_back(j);
    nl.offsets.push_back(static_cast<Index>(nl.indices.size()));
  }
  return nl;
}

// sum_alpha c_alpha x^alpha over all exponents of total degree <= p, with exact derivatives.
template <int D>
struct Polynomial {
  std::vector<std::array<int, D>> exponent;
  std::vector<double> coef;

  Polynomial(int p, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::array<int, 3> e{};
    for (e[0] = 0; e[0] <= p; ++e[0])
      for (e[1] = 0; e[1] <= (D > 1 ? p : 0); ++e[1])
        for (e[2] = 0; e[2] <= (D > 2 ? p : 0); ++e[2]) {
          if (e[0] + e[1] + e[2] > p) continue;
          std::array<int, D> ex;
          for (int a = 0; a < D; ++a) ex[a] = e[a];
          exponent.push_back(ex);
          coef.push_back(u(rng));
        }
  }
  // d^|k| / dx^k with k given as derivative counts per axis.
  double eval(const Vec<D>& x, const std::array<int, D>& k = {}) const {
    double sum = 0.0;
    for (std::size_t t = 0; t < coef.size(); ++t) {
      double term = coef[t];
      for (int a = 0; a < D; ++a) {
        const int e = exponent[t][a];
        if (k[a] > e) { term = 0.0; break; }
        for (int q = 0; q < k[a]; ++q) term *= e - q;
        term *= std::pow(x[a], e - k[a]);
      }
      sum += term;
    }
    return sum;
  }
};

// Smooth non-polynomial field prod_a g_a(x_a): sin(1.7 x + 0.3), exp(0.8 y), cos(1.3 z - 0.4).
template <int D>
double smooth(const Vec<D>& x, const std::array<int, D>& k = {}) {
  double v = 1.0;
  for (int a = 0; a < D; ++a) {
    const double t = x[a];
    switch (a) {
      case 0: v *= std::pow(1.7, k[a]) * std::sin(1.7 * t + 0.3 + k[a] * M_PI / 2); break;
      case 1: v *= std::pow(0.8, k[a]) * std::exp(0.8 * t); break;
      default: v *= std::pow(1.3, k[a]) * std::cos(1.3 * t - 0.4 + k[a] * M_PI / 2); break;
    }
  }
  return v;
}

// Derivative counts of operator row r: first derivatives, then xx, xy, ... (a <= b).
template <int D>
std::array<int, D> derivative_counts(int row) {
  std::array<int, D> k{};
  if (row < D) {
    k[row] = 1;
    return k;
  }
  int r = row - D;
  for (int a = 0; a < D; ++a)
    for (int b = a; b < D; ++b)
      if (r-- == 0) {
        ++k[a];
        ++k[b];
        return k;
      }
  return k;
}

}  // namespace lpm::test
