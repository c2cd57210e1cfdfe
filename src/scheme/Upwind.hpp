#pragma once
// Pointwise upwind updates of the Lagrangian Euler equations along one sweep direction
// (METHOD.md section 2). In a sweep along axis k only the u_k-type terms act:
//   V_t = V u_x,  u_t = -V P_x,  P_t = -V K u_x     (x = x_k, u = u_k)
// diagonalised into characteristics w0 = V + P/K (speed 0), w+ = sqrt(K) u + P (speed +c) and
// w- = -sqrt(K) u + P (speed -c), each upwinded: w+ from the left (l), w- from the right (r).
//
// Second order (modified Beam-Warming): w^{n+1} = w - dt lambda w_x + dt^2/2 lambda^2 w_xx with
// one-sided second-order w_x, w_xx on the upwind side (the paper's frozen-A scheme). The
// corrected scheme adds the terms of the full second time derivative that the frozen-A
// scheme drops (METHOD.md section 2), with G = V K and centred first derivatives:
//   u_tt - c^2 u_xx = V G_x u_x                     (G_x = gamma P_x for both EOS)
//   P_tt - c^2 P_xx = G V_x P_x + (1 + gamma) G u_x^2   (from -G_t u_x = gamma G u_x^2)
//   V_tt + V^2 P_xx = -V V_x P_x                    (V_tt = V (u_t)_x = -V (V P_x)_x)
// We derived V_tt directly rather than updating V isentropically from P; for the frozen part
// V follows from w0 being constant, V_t = -P_t / K.
#include <cmath>

namespace lpm {

// One-sided and centred derivatives of one field along the sweep axis at one particle.
struct OneSidedDerivatives {
  double left = 0.0, right = 0.0;        // first derivative from the left / right stencil
  double left2 = 0.0, right2 = 0.0;      // second derivative from the left / right stencil
  double centred() const { return 0.5 * (left + right); }
};

struct SweepState {
  double V, u, P;
};

// Material properties the update needs at this state: K and G = V K, and gamma (G_t = gamma P_t).
struct SweepMaterial {
  double K, gamma;
};

enum class SecondOrderTerms { None, Frozen, Full };

// Time derivatives (rates) such that state^{n+1} = state^n + dt * rate.
// For SecondOrderTerms::None this is the first-order upwind rate (paper eqs. 3-5); otherwise it
// includes dt/2 times the second time derivative as described above.
inline SweepState upwind_rate(const SweepState& s, const SweepMaterial& m, const OneSidedDerivatives& du,
                              const OneSidedDerivatives& dP, const OneSidedDerivatives& dV, double dt,
                              SecondOrderTerms terms) {
  const double a = std::sqrt(m.K);
  const double c = s.V * a;
  // First-order upwind characteristic rates.
  double wp_t = -c * (a * du.left + dP.left);     // w+ = a u + P, speed +c
  double wm_t = c * (-a * du.right + dP.right);   // w- = -a u + P, speed -c
  if (terms != SecondOrderTerms::None) {
    const double half_dt_c2 = 0.5 * dt * c * c;
    wp_t += half_dt_c2 * (a * du.left2 + dP.left2);
    wm_t += half_dt_c2 * (-a * du.right2 + dP.right2);
  }
  SweepState r;
  r.u = (wp_t - wm_t) / (2.0 * a);
  r.P = 0.5 * (wp_t + wm_t);
  r.V = -r.P / m.K;  // w0 = V + P/K is carried unchanged at speed 0
  if (terms == SecondOrderTerms::Full) {
    const double G = s.V * m.K;
    const double ux = du.centred(), Px = dP.centred(), Vx = dV.centred();
    const double half_dt = 0.5 * dt;
    r.u += half_dt * s.V * m.gamma * Px * ux;
    r.P += half_dt * (G * Vx * Px + (1.0 + m.gamma) * G * ux * ux);
    r.V += half_dt * (-s.V * Vx * Px);
  }
  return r;
}

}  // namespace lpm
