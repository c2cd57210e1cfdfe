#pragma once
// Noh's implosion (W. F. Noh 1987, J. Comput. Phys. 72, 78-120): a polytropic gas of density
// rho0 flowing towards the centre with speed u0 in `dimension` dimensions (planar, cylindrical,
// spherical). In the limit of zero ambient pressure an infinitely strong shock moves out at
// u0 (gamma - 1)/2 and leaves the gas at rest behind it with
//     rho = rho0 ((gamma + 1)/(gamma - 1))^dimension,   P = (gamma - 1)/2 rho u0^2;
// ahead of it the inflow converges, rho = rho0 (1 + u0 t / r)^(dimension - 1), and compresses the
// ambient pressure isentropically, P = P0 (rho/rho0)^gamma (the jump neglects P0; with P0 = 1e-6
// rho0 u0^2 its effect on the post-shock state is of relative size 1e-6).
#include <cmath>

#include "reference/ExactRiemann.hpp"

namespace lpm {

struct NohSolution {
  double gamma, density, speed, pressure;
  int dimension;

  double shock_radius(double t) const { return 0.5 * (gamma - 1.0) * speed * t; }
  double post_shock_density() const { return density * std::pow((gamma + 1.0) / (gamma - 1.0), dimension); }
  double post_shock_pressure() const { return 0.5 * (gamma - 1.0) * post_shock_density() * speed * speed; }

  // State at radius r; u is the radial velocity.
  PrimitiveState at(double r, double t) const {
    if (r < shock_radius(t)) return {post_shock_density(), 0.0, post_shock_pressure()};
    const double rho = r > 0.0 ? density * std::pow(1.0 + speed * t / r, dimension - 1) : density;
    return {rho, -speed, pressure * std::pow(rho / density, gamma)};
  }
};

}  // namespace lpm
