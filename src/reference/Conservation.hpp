#pragma once
// Totals of the conserved quantities over the particles, for the run summary:
//   mass      sum m_i
//   momentum  sum m_i u_i
//   energy    sum m_i (e(P_i, V_i) + |u_i|^2 / 2)     (e of the particle's EOS)
// In radial 1D geometry m is the mass per unit solid angle (or per radian and length), so the
// sums are the totals over the ball or cylinder up to that factor and momentum has no meaning.
// Which of them a run keeps depends on its boundaries: walls keep mass and energy (they do no
// work) but not momentum; free surfaces at zero vacuum pressure keep all three; outflow sides let
// them leave.
#include <cmath>
#include <span>
#include <vector>

#include "eos/Eos.hpp"
#include "particles/Particles.hpp"

namespace lpm {

template <int D>
struct Totals {
  double mass = 0.0;
  Vec<D> momentum = Vec<D>::Zero();
  double energy = 0.0;
  double momentum_scale = 0.0;  // sum m |u|: the size momentum changes are measured against
};

template <int D>
Totals<D> totals(const Particles<D>& p, const std::vector<Eos>& materials) {
  Totals<D> t;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = p.m[i];
    t.mass += m;
    t.momentum += m * p.u[i];
    t.momentum_scale += m * p.u[i].norm();
    t.energy += m * (internal_energy(materials[p.material[i]], p.P[i], p.V[i]) + 0.5 * p.u[i].squaredNorm());
  }
  return t;
}

// (end - start) / |start|; 0 when both are 0, infinite when only start is.
inline double relative_change(double start, double end) {
  if (start == end) return 0.0;
  return (end - start) / std::abs(start);
}

}  // namespace lpm
