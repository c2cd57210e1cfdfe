#pragma once
// Discrete error norms over weighted samples.
//     L1 = sum w_i |e_i| / sum w_i,  L2 = sqrt(sum w_i e_i^2 / sum w_i),  Linf = max |e_i|
// with e_i = numerical_i - exact_i. For particles pass w_i = m_i V_i (mass times specific volume,
// i.e. the particle's volume), so that L1 and L2 are quadratures of volume integrals divided by
// the total volume: the mean absolute (RMS) error over the domain, independent of how unevenly
// the particles are spaced. For a uniform grid all weights may be equal.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

namespace lpm {

struct ErrorNorms {
  double L1, L2, Linf;
};

inline ErrorNorms error_norms(std::span<const double> numerical, std::span<const double> exact,
                              std::span<const double> weights) {
  if (numerical.size() != exact.size() || numerical.size() != weights.size())
    throw std::invalid_argument("error_norms: sizes differ");
  if (numerical.empty()) throw std::invalid_argument("error_norms: no samples");
  double wsum = 0.0, l1 = 0.0, l2 = 0.0, linf = 0.0;
  bool any_nan = false;
  for (std::size_t i = 0; i < numerical.size(); ++i) {
    if (!(weights[i] >= 0.0)) throw std::invalid_argument("error_norms: negative or NaN weight");
    const double e = std::abs(numerical[i] - exact[i]);
    wsum += weights[i];
    l1 += weights[i] * e;
    l2 += weights[i] * e * e;
    any_nan = any_nan || std::isnan(e);
    linf = std::max(linf, e);
  }
  if (!(wsum > 0.0)) throw std::invalid_argument("error_norms: total weight must be positive");
  // A NaN sample must not hide behind std::max.
  return {l1 / wsum, std::sqrt(l2 / wsum), any_nan ? std::numeric_limits<double>::quiet_NaN() : linf};
}

// Exact values from a function of the sample position (any position type: double, Vec<D>, ...).
template <class Position, class ExactFn>
ErrorNorms error_norms(std::span<const Position> positions, std::span<const double> numerical, ExactFn&& exact,
                       std::span<const double> weights) {
  if (positions.size() != numerical.size()) throw std::invalid_argument("error_norms: sizes differ");
  std::vector<double> e(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) e[i] = exact(positions[i]);
  return error_norms(numerical, std::span<const double>(e), weights);
}

}  // namespace lpm
