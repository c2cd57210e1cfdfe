#pragma once
// Fine-grid Eulerian reference solver for the 1D Euler equations with a stiffened-gas EOS
// (P = (gamma - 1) rho e - gamma Pinf; einf is irrelevant here and taken as 0), planar or with
// radial symmetry. Finite volumes on a uniform grid: piecewise-linear reconstruction of the
// primitive variables (rho, u, P) with a slope limiter, HLLC fluxes, SSP-RK3 in time, CFL step
// with the last step shortened to land exactly on t_end. This is the configuration METHOD.md
// section 6 quotes as "PLM, HLLC, RK3".
//
// Radial symmetry (geometry_alpha = 1 cylinder, 2 sphere, x = r >= 0): the cell update is
//     d/dt (V_i U_i) = -(A_{i+1/2} F_{i+1/2} - A_{i-1/2} F_{i-1/2}) + (A_{i+1/2} - A_{i-1/2}) (0, P_i, 0)
// with exact cell volumes V_i and face areas A = r^alpha (per unit solid angle), so mass and energy
// are conserved to round-off, and a fluid at rest with uniform pressure stays at rest exactly
// (well balanced): the pressure source cancels the area-weighted pressure fluxes term by term.
// Put a Reflective boundary at r = 0.
//
// Initial data: cell averages of the conserved variables (rho, rho u, E) from a 3-point
// Gauss-Legendre rule per cell (volume weighted in radial geometry) applied to the point values
// of initial(x). Output: primitive values of the cell averages at the cell centres.
#include <functional>
#include <string>
#include <vector>

#include "reference/ExactRiemann.hpp"

namespace lpm {

struct GridSolverOptions {
  enum class Boundary { Periodic, Transmissive, Reflective };
  int cells = 100;
  double x_lo = 0.0, x_hi = 1.0;
  double cfl = 0.8;
  Boundary left = Boundary::Transmissive, right = Boundary::Transmissive;
  int geometry_alpha = 0;
  std::string limiter = "mc";  // "mc", "minmod" or "van_leer"
};

struct GridSolution {
  std::vector<double> x, rho, u, p;  // cell centres and primitive values there
  double time = 0.0;
  long steps = 0;
  double x_lo = 0.0, x_hi = 1.0;
  bool periodic = false;
};

// Throws std::invalid_argument for bad options (cells < 2, empty interval, unknown limiter,
// mismatched periodic boundaries, radial geometry with x_lo < 0) and std::runtime_error if the
// state becomes invalid (rho <= 0 or P <= -Pinf).
GridSolution solve_on_grid(const GridSolverOptions& options, const RiemannMaterial& material,
                           const std::function<PrimitiveState(double x)>& initial, double t_end);

// Piecewise-linear interpolation between cell centres. Periodic solutions wrap around; otherwise
// the end values are held constant beyond the first and last centres.
PrimitiveState interpolate(const GridSolution& solution, double x);

}  // namespace lpm
