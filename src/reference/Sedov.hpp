#pragma once
// The Sedov-Taylor point blast (L. I. Sedov 1959, "Similarity and Dimensional Methods in
// Mechanics", ch. IV; G. I. Taylor 1950): energy E released at a point (planar: a plane, both
// sides; cylindrical: a line, per unit length; spherical) in a polytropic gas of density rho0 at
// zero pressure. The shock radius is R(t) = xi0 (E t^2 / rho0)^(1/(nu+2)), nu the dimension.
//
// Method: the self-similar ODEs are integrated numerically, as in Kamm & Timmes (2007, LA-UR-07-2849)
// for the standard cases but without their closed forms. With xi = r/R, delta = 2/(nu+2) and
//     u = R' f(xi),  rho = rho0 g(xi),  P = rho0 R'^2 h(xi),
// mass, momentum and entropy (P/rho^gamma constant along paths) give, with a = f - xi and
// c2 = gamma h / g,
//     f' = [-(delta-1)/delta f a + c2 (nu-1) f / xi + 2 (delta-1)/delta h/g] / (a^2 - c2),
//     g' = -g (f' + (nu-1) f/xi) / a,
//     h' = h (gamma g'/g - 2 (delta-1) / (delta a)),
// integrated by RK4 in ln xi from the strong-shock state f = h = 2/(gamma+1), g = (gamma+1)/(gamma-1)
// at xi = 1 down to xi = 1e-6 (a^2 < c2 all the way: no sonic point). The energy integral
//     E = sigma rho0 R^nu R'^2 I,  I = int_0^1 (g f^2/2 + h/(gamma-1)) xi^(nu-1) dxi,
// sigma = 2, 2 pi, 4 pi, fixes xi0 = (delta^2 sigma I)^(-1/(nu+2)): 1.0040 (cylindrical) and
// 1.0328 (spherical) for gamma = 1.4, the values of Kamm & Timmes' Table 3.
#include <vector>

#include "reference/ExactRiemann.hpp"

namespace lpm {

class SedovSolution {
 public:
  // Throws std::invalid_argument unless gamma > 1, 1 <= dimension <= 3, energy, density > 0.
  SedovSolution(double gamma, int dimension, double energy, double density, double ambient_pressure = 0.0);

  double xi0() const { return xi0_; }
  double shock_radius(double t) const;
  // Immediately behind the shock: rho0 (gamma+1)/(gamma-1), u = 2 R'/(gamma+1), P = 2 rho0 R'^2/(gamma+1).
  PrimitiveState post_shock(double t) const;
  // State at radius r (u radial); ahead of the shock (and at t <= 0) the ambient gas at rest.
  PrimitiveState at(double r, double t) const;

 private:
  double gamma_, energy_, density_, ambient_;
  int nu_;
  double xi0_ = 0.0;
  std::vector<double> eta_, f_, g_, h_;  // eta = ln xi, decreasing from 0
};

}  // namespace lpm
