#pragma once
// The benchmarks' particle set: a cell-centred lattice of per_axis^D particles in the unit box,
// rho = 1, a small pressure wave along x, so every scheme has non-trivial work.
#include <cmath>
#include <numbers>

#include "particles/Particles.hpp"

namespace lpm::bench {

template <int D>
Particles<D> lattice(int per_axis) {
  Particles<D> p;
  const double h = 1.0 / per_axis;
  long n = 1;
  for (int k = 0; k < D; ++k) n *= per_axis;
  p.reserve(n);
  for (long i = 0; i < n; ++i) {
    Vec<D> x;
    long r = i;
    for (int k = 0; k < D; ++k) {
      x[k] = (static_cast<double>(r % per_axis) + 0.5) * h;
      r /= per_axis;
    }
    const double P = 1.0 + 1e-3 * std::sin(2 * std::numbers::pi * x[0]);
    p.push_back(x, Vec<D>::Zero(), 1.0, P, std::pow(h, D), i, 0);
  }
  return p;
}

}  // namespace lpm::bench
