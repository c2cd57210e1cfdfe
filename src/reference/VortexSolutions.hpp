#pragma once
// Exact steady vortices of the 2D Euler equations (columns along z in 3D). Each gives the state
// at an offset (dx, dy) from the vortex centre, with the velocity relative to the background
// flow; advected by a uniform background velocity they are exact solutions by Galilean
// invariance. Header-only: scene/ uses them as initial conditions, reference/ as exact solutions.
#include <cmath>
#include <numbers>

namespace lpm {

struct VortexState {
  double density, pressure;
  double u, v;  // velocity relative to the background
};

// Isentropic vortex of Yee, Sandham & Djomehri (1999), J. Comput. Phys. 150, 199-238, for a
// polytropic gas around the background (density, pressure), with T = P/rho:
//     du = beta/(2 pi) exp((1 - r^2)/2) (-dy, dx),
//     T  = T_inf - (gamma - 1) beta^2 / (8 gamma pi^2) exp(1 - r^2),
// and the background's entropy P/rho^gamma everywhere, so rho = (T / S)^(1/(gamma-1)). Radial
// balance dP/dr = rho u_phi^2 / r holds exactly.
struct YeeVortex {
  double gamma, density, pressure, strength;

  VortexState at(double dx, double dy) const {
    const double r2 = dx * dx + dy * dy;
    const double du = strength / (2.0 * std::numbers::pi) * std::exp(0.5 * (1.0 - r2));
    const double S = pressure / std::pow(density, gamma);
    const double T = pressure / density -
                     (gamma - 1.0) * strength * strength / (8.0 * gamma * std::numbers::pi * std::numbers::pi) *
                         std::exp(1.0 - r2);
    const double rho = std::pow(T / S, 1.0 / (gamma - 1.0));
    return {rho, rho * T, -dy * du, dx * du};
  }
};

// Gresho & Chan (1990), Int. J. Numer. Methods Fluids 11, 621-659: uniform density, azimuthal
// velocity U s for s = r/R < 1, U (2 - s) for 1 <= s < 2, 0 beyond, and the pressure of radial
// balance dP/dr = rho u_phi^2 / r from P = pressure at the centre:
//     P = pressure + rho U^2 g(s),  g = s^2/2 (s < 1),  4 ln s - 4 s + s^2/2 + 4 (1 <= s < 2),
//     4 ln 2 - 2 (s >= 2).
// The standard case is rho = 1, U = 1, R = 0.2, pressure = 5.
struct GreshoVortex {
  double density, pressure, speed, radius;

  VortexState at(double dx, double dy) const {
    const double r = std::hypot(dx, dy), s = r / radius;
    double shape, g;
    if (s < 1.0) {
      shape = s;
      g = 0.5 * s * s;
    } else if (s < 2.0) {
      shape = 2.0 - s;
      g = 4.0 * std::log(s) - 4.0 * s + 0.5 * s * s + 4.0;
    } else {
      shape = 0.0;
      g = 4.0 * std::numbers::ln2 - 2.0;
    }
    const double uphi = speed * shape;
    const double P = pressure + density * speed * speed * g;
    if (r == 0.0) return {density, P, 0.0, 0.0};
    return {density, P, -dy / r * uphi, dx / r * uphi};
  }
};

}  // namespace lpm
