#pragma once
// The characteristic decomposition of the 1D Lagrangian Euler equations along one direction,
//   V_t = V u_x,  u_t = -V P_x,  P_t = -V K u_x    (x along the direction, u the velocity along it)
// at a reference state with K = bulk_modulus_K (eos/Eos.hpp) and Z = sqrt(K): of increments,
// derivatives or rates d = (dV, du, dP) of the state,
//   w0 = dP + K dV   (speed 0, the entropy wave),
//   w+ = dP + Z du   (speed +c),   w- = dP - Z du   (speed -c).
// Every form takes them from here: the particle sweeps (Upwind.hpp), the particle method of lines
// (forms/particle), the slopes of the 1D and pairwise conservative forms (Conservative1D.hpp,
// PairwiseFlux.hpp) and the WENO reconstruction of forms/conservative1d.
#include <array>

namespace lpm {

struct Characteristics {
  double w0, wp, wm;
};

// The acoustic pair alone: w+ and w- of (du, dP).
inline double plus_wave(double du, double dP, double Z) { return dP + Z * du; }
inline double minus_wave(double du, double dP, double Z) { return dP - Z * du; }

inline Characteristics to_characteristics(const std::array<double, 3>& d, double K, double Z) {
  return {d[2] + K * d[0], plus_wave(d[1], d[2], Z), minus_wave(d[1], d[2], Z)};
}

// (dV, du, dP) of characteristic parts w.
inline std::array<double, 3> from_characteristics(const Characteristics& w, double K, double Z) {
  const double dP = 0.5 * (w.wp + w.wm);
  return {(w.w0 - dP) / K, (w.wp - w.wm) / (2.0 * Z), dP};
}

}  // namespace lpm
