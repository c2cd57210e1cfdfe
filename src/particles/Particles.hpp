#pragma once
// Struct-of-arrays particle state. Each particle is a Lagrangian cell of fixed mass m;
// V = 1/rho is its specific volume. Derived quantities (c, K) are computed from the EOS
// when needed, not stored.
#include <cstdint>
#include <vector>

#include "geometry/Vec.hpp"

namespace lpm {

template <int D>
struct Particles {
  std::vector<Vec<D>> x;        // position
  std::vector<Vec<D>> u;        // velocity
  std::vector<double> V;        // specific volume 1/rho
  std::vector<double> P;        // pressure
  std::vector<double> m;        // mass
  std::vector<std::int64_t> id; // stable identifier, survives reordering
  std::vector<std::int32_t> material;  // index into the scene's material table

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n) {
    x.resize(n, Vec<D>::Zero());
    u.resize(n, Vec<D>::Zero());
    V.resize(n, 0.0);
    P.resize(n, 0.0);
    m.resize(n, 0.0);
    id.resize(n, 0);
    material.resize(n, 0);
  }

  void reserve(std::size_t n) {
    x.reserve(n); u.reserve(n); V.reserve(n); P.reserve(n);
    m.reserve(n); id.reserve(n); material.reserve(n);
  }

  void push_back(const Vec<D>& xi, const Vec<D>& ui, double Vi, double Pi, double mi,
                 std::int64_t idi, std::int32_t mat) {
    x.push_back(xi); u.push_back(ui); V.push_back(Vi); P.push_back(Pi);
    m.push_back(mi); id.push_back(idi); material.push_back(mat);
  }
};

}  // namespace lpm
