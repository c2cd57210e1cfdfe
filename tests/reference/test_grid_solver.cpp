#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <vector>

#include "reference/ErrorNorms.hpp"
#include "reference/ExactRiemann.hpp"
#include "reference/GridSolver.hpp"

using namespace lpm;
using Boundary = GridSolverOptions::Boundary;

namespace {

constexpr RiemannMaterial kAir{1.4, 0.0};
constexpr RiemannMaterial kPulseGas{5.0 / 3.0, 0.0};

std::vector<double> cell_weights(const GridSolution& s, int alpha) {
  const double h = (s.x_hi - s.x_lo) / s.x.size();
  std::vector<double> w(s.x.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = h * std::pow(s.x[i], alpha);
  return w;
}

double order(double e_coarse, double e_fine) { return std::log2(e_coarse / e_fine); }

// L1 of the field against another grid solution (interpolated at this grid's centres).
double l1_against(const GridSolution& s, const std::vector<double> GridSolution::*field, const GridSolution& ref,
                  double PrimitiveState::*component, int alpha = 0) {
  std::vector<double> exact(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) exact[i] = interpolate(ref, s.x[i]).*component;
  const std::vector<double> w = cell_weights(s, alpha);
  return error_norms(std::span<const double>(s.*field), exact, w).L1;
}

GridSolution sod(int cells) {
  GridSolverOptions o;
  o.cells = cells;
  o.x_lo = 0.0;
  o.x_hi = 1.0;
  return solve_on_grid(o, kAir, [](double x) { return x < 0.5 ? PrimitiveState{1.0, 0.0, 1.0} : PrimitiveState{0.125, 0.0, 0.1}; },
                       0.2);
}

PrimitiveState pulse(double x) { return {0.01, 0.0, 5.0 + 2.0 * std::exp(-100.0 * x * x)}; }

GridSolution pulse_run(int cells, double t) {
  GridSolverOptions o;
  o.cells = cells;
  o.x_lo = -1.5;
  o.x_hi = 1.5;
  o.left = o.right = Boundary::Periodic;
  return solve_on_grid(o, kPulseGas, pulse, t);
}

GridSolution radial_pulse(int cells, int alpha) {
  GridSolverOptions o;
  o.cells = cells;
  o.x_lo = 0.0;
  o.x_hi = 1.0;
  o.left = Boundary::Reflective;
  o.right = Boundary::Transmissive;
  o.geometry_alpha = alpha;
  return solve_on_grid(o, kAir, [](double r) { return PrimitiveState{1.0, 0.0, 1.0 + 0.2 * std::exp(-40.0 * r * r)}; },
                       0.25);
}

}  // namespace

TEST_CASE("Grid solver: Sod converges to the exact solution", "[reference][grid]") {
  const ExactRiemannSolution exact = solve_riemann({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, kAir);
  std::vector<double> errors;
  for (int n : {100, 200, 400, 800}) {
    const GridSolution s = sod(n);
    REQUIRE(s.time == 0.2);
    const std::vector<double> w = cell_weights(s, 0);
    const double e = error_norms(std::span<const double>(s.x), std::span<const double>(s.rho),
                                 [&](double x) { return exact.sample(x, 0.2, 0.5).rho; }, w)
                         .L1;
    errors.push_back(e);
  }
  // Discontinuities cap the order: 1 at the shock, m/(m+1) = 2/3 at the contact for a scheme of
  // order m = 2, which takes over as N grows (measured 0.96, 0.87, 0.82 per doubling).
  const double overall = order(errors[0], errors[3]) / 3.0;
  INFO("L1(rho) " << errors[0] << " ... " << errors[3] << " mean order " << overall);
  CHECK(overall >= 0.8);
  for (std::size_t k = 1; k < errors.size(); ++k) {
    INFO("N = " << (100 << k) << " L1(rho) = " << errors[k] << " order " << order(errors[k - 1], errors[k]));
    CHECK(order(errors[k - 1], errors[k]) >= 0.75);
  }
  // Absolute level: second-order MUSCL codes reach ~2-3e-3 at 400 cells on Sod.
  CHECK(errors[2] < 4e-3);
}

TEST_CASE("Grid solver: second order on the smooth Gaussian pulse (t = 0.01)", "[reference][grid]") {
  const GridSolution ref = pulse_run(6400, 0.01);
  std::vector<double> errors;
  for (int n : {200, 400, 800}) errors.push_back(l1_against(pulse_run(n, 0.01), &GridSolution::p, ref, &PrimitiveState::p));
  for (std::size_t k = 1; k < errors.size(); ++k) {
    INFO("N = " << (200 << k) << " L1(P) = " << errors[k] << " order " << order(errors[k - 1], errors[k]));
    // Smooth solution: nominal order 2; limiter clipping at the pulse peaks costs a little at
    // coarse resolution. The reference has 8x the resolution, contributing <2% of the error.
    CHECK(order(errors[k - 1], errors[k]) >= 1.8);
  }
}

TEST_CASE("Grid solver: uniform states stay uniform", "[reference][grid]") {
  const PrimitiveState state{1.3, 0.7, 2.5};
  for (Boundary b : {Boundary::Periodic, Boundary::Transmissive}) {
    GridSolverOptions o;
    o.cells = 50;
    o.left = o.right = b;
    const GridSolution s = solve_on_grid(o, RiemannMaterial{6.0, 7000.0}, [&](double) { return state; }, 0.01);
    CHECK(s.steps > 10);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      // Only round-off: the fluxes of identical states are the exact physical flux.
      CHECK(std::abs(s.rho[i] - state.rho) <= 1e-13);
      CHECK(std::abs(s.u[i] - state.u) <= 1e-12);
      CHECK(std::abs(s.p[i] - state.p) <= 1e-9);  // P = (gamma-1) E - gamma Pinf loses 4 digits to Pinf
    }
  }
  GridSolverOptions o;
  o.cells = 50;
  o.left = o.right = Boundary::Reflective;
  const GridSolution s = solve_on_grid(o, kAir, [](double) { return PrimitiveState{1.0, 0.0, 1.0}; }, 0.5);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    CHECK(s.u[i] == 0.0);
    CHECK(std::abs(s.p[i] - 1.0) <= 1e-14);
  }
}

TEST_CASE("Grid solver: radial geometry is well balanced at rest", "[reference][grid]") {
  for (int alpha : {1, 2}) {
    GridSolverOptions o;
    o.cells = 64;
    o.left = Boundary::Reflective;
    o.right = Boundary::Reflective;
    o.geometry_alpha = alpha;
    const GridSolution s = solve_on_grid(o, RiemannMaterial{6.0, 7000.0}, [](double) { return PrimitiveState{1.0, 0.0, 3.0}; }, 0.05);
    CHECK(s.steps > 10);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      // Round-off only: the pressure source cancels the area-weighted face pressures exactly in
      // exact arithmetic. P is recovered from E ~ (P + gamma Pinf)/(gamma-1), so its round-off
      // scale is eps (P + Pinf) per step, accumulated over the steps: measured 2.4e-13 (P + Pinf).
      CHECK(std::abs(s.u[i]) <= 1e-12);
      CHECK(std::abs(s.p[i] - 3.0) <= 1e-12 * (3.0 + 7000.0));
    }
  }
}

TEST_CASE("Grid solver: radial pulses converge at second order (self-convergence)", "[reference][grid]") {
  for (int alpha : {1, 2}) {
    INFO("alpha = " << alpha);
    const GridSolution ref = radial_pulse(1600, alpha);
    std::vector<double> errors;
    for (int n : {100, 200, 400})
      errors.push_back(l1_against(radial_pulse(n, alpha), &GridSolution::p, ref, &PrimitiveState::p, alpha));
    for (std::size_t k = 1; k < errors.size(); ++k) {
      INFO("N = " << (100 << k) << " L1(P) = " << errors[k] << " order " << order(errors[k - 1], errors[k]));
      // Smooth solution with the centre of symmetry inside; the required 1.7 leaves room for the
      // limiter at the extrema (the reference at 4x-16x resolution contributes < 7%).
      CHECK(order(errors[k - 1], errors[k]) >= 1.7);
    }
  }
}

TEST_CASE("Grid solver: reflective wall equals the mirrored problem", "[reference][grid]") {
  // A stream hitting a wall is the half of two colliding streams.
  auto stream = [](double x) { return PrimitiveState{1.0 + 0.3 * std::cos(3.0 * x), x < 0.0 ? 1.0 : -1.0, 1.0}; };
  GridSolverOptions full;
  full.cells = 200;
  full.x_lo = -1.0;
  const GridSolution f = solve_on_grid(full, kAir, stream, 0.2);
  GridSolverOptions half;
  half.cells = 100;
  half.x_lo = 0.0;
  half.left = Boundary::Reflective;
  const GridSolution h = solve_on_grid(half, kAir, [&](double x) { return stream(x); }, 0.2);
  REQUIRE(f.steps == h.steps);
  for (int i = 0; i < 100; ++i) {
    // Same arithmetic up to the order of floating-point sums in the symmetric fluxes.
    CHECK(std::abs(h.rho[i] - f.rho[100 + i]) <= 1e-12);
    CHECK(std::abs(h.u[i] - f.u[100 + i]) <= 1e-12);
    CHECK(std::abs(h.p[i] - f.p[100 + i]) <= 1e-12);
  }
}

TEST_CASE("Grid solver: conservation and exact output time", "[reference][grid]") {
  for (int alpha : {0, 2}) {
    GridSolverOptions o;
    o.cells = 80;
    o.left = o.right = alpha == 0 ? Boundary::Periodic : Boundary::Reflective;
    o.geometry_alpha = alpha;
    o.x_lo = alpha == 0 ? -1.0 : 0.0;
    auto init = [](double x) { return PrimitiveState{1.0 + 0.5 * std::exp(-20 * x * x), 0.0, 1.0 + std::exp(-20 * x * x)}; };
    const GridSolution s0 = solve_on_grid(o, kAir, init, 0.0);
    const GridSolution s1 = solve_on_grid(o, kAir, init, 0.3137);
    CHECK(s0.steps == 0);
    CHECK(s1.time == 0.3137);
    const double h = (s0.x_hi - s0.x_lo) / s0.x.size();
    double m0 = 0.0, m1 = 0.0;
    for (std::size_t i = 0; i < s0.x.size(); ++i) {
      const double r = s0.x[i];
      const double volume = alpha == 0 ? h : (std::pow(r + 0.5 * h, 3) - std::pow(r - 0.5 * h, 3)) / 3.0;
      m0 += volume * s0.rho[i];
      m1 += volume * s1.rho[i];
    }
    // The flux form conserves mass to round-off (the faces at r = 0 have zero area).
    CHECK(std::abs(m1 - m0) <= 1e-13 * m0);
  }
}

TEST_CASE("Grid solver: stiffened-gas shock tube converges to the exact solution", "[reference][grid]") {
  const RiemannMaterial liquid{6.0, 7000.0};
  const PrimitiveState L{1.0, 0.0, 2e4}, R{0.9, 0.0, 10.0};
  const ExactRiemannSolution exact = solve_riemann(L, R, liquid);
  std::vector<double> errors;
  for (int n : {100, 200, 400}) {
    GridSolverOptions o;
    o.cells = n;
    const double t = 0.0008;  // all waves stay inside [0, 1]
    const GridSolution s = solve_on_grid(o, liquid, [&](double x) { return x < 0.5 ? L : R; }, t);
    const std::vector<double> w = cell_weights(s, 0);
    errors.push_back(error_norms(std::span<const double>(s.x), std::span<const double>(s.p),
                                 [&](double x) { return exact.sample(x, t, 0.5).p; }, w)
                         .L1);
  }
  for (std::size_t k = 1; k < errors.size(); ++k) {
    INFO("N = " << (100 << k) << " L1(P) = " << errors[k] << " order " << order(errors[k - 1], errors[k]));
    // Pressure is continuous at the contact, so the shock and fan dominate: order near 1.
    CHECK(order(errors[k - 1], errors[k]) >= 0.8);
  }
}

TEST_CASE("Grid solver: interpolation", "[reference][grid]") {
  GridSolution s;
  s.x_lo = 0.0;
  s.x_hi = 1.0;
  for (int i = 0; i < 10; ++i) {
    s.x.push_back(0.05 + 0.1 * i);
    s.rho.push_back(1.0 + 2.0 * s.x.back());
    s.u.push_back(i);
    s.p.push_back(3.0);
  }
  CHECK(interpolate(s, 0.33).rho == Approx(1.66).epsilon(1e-14));
  CHECK(interpolate(s, 0.01).rho == s.rho.front());
  CHECK(interpolate(s, 0.99).rho == s.rho.back());
  s.periodic = true;
  // Between the last centre (0.95, u = 9) and the first one wrapped (1.05, u = 0).
  CHECK(interpolate(s, 1.0).u == Approx(4.5).epsilon(1e-14));
  CHECK(interpolate(s, 0.0).u == Approx(4.5).epsilon(1e-14));
  CHECK(interpolate(s, 2.33).u == Approx(interpolate(s, 0.33).u).epsilon(1e-12));
}

TEST_CASE("Grid solver: rejects bad options", "[reference][grid]") {
  auto init = [](double) { return PrimitiveState{1.0, 0.0, 1.0}; };
  GridSolverOptions o;
  o.limiter = "superbee";
  CHECK_THROWS_AS(solve_on_grid(o, kAir, init, 0.1), std::invalid_argument);
  o.limiter = "mc";
  o.left = Boundary::Periodic;
  CHECK_THROWS_AS(solve_on_grid(o, kAir, init, 0.1), std::invalid_argument);
  o.left = Boundary::Reflective;
  o.x_lo = -1.0;
  o.geometry_alpha = 2;
  CHECK_THROWS_AS(solve_on_grid(o, kAir, init, 0.1), std::invalid_argument);
  GridSolverOptions ok;
  CHECK_THROWS_AS(solve_on_grid(ok, kAir, [](double) { return PrimitiveState{1.0, 0.0, -1.0}; }, 0.1),
                  std::invalid_argument);
}

TEST_CASE("Grid solver: Gaussian pulse L1(P) table against a 19200-cell run", "[reference][grid][slow]") {
  // L1 here is the mean over the domain (error_norms divides by the total length 3); the
  // integral int |e| dx is 3 times larger.
  for (double t : {0.01, 0.04}) {
    const GridSolution ref = pulse_run(19200, t);
    double previous = 0.0;
    for (int n : {300, 600, 1200, 2400}) {
      const double e = l1_against(pulse_run(n, t), &GridSolution::p, ref, &PrimitiveState::p);
      std::printf("pulse t = %.2f  N = %5d  L1(P) = %.4e  order %s\n", t, n, e,
                  previous > 0 ? std::to_string(order(previous, e)).c_str() : "-");
      if (n == 1200 && t == 0.01) {
        // METHOD.md quotes 4.3e-4 at 1200 cells for a PLM-HLLC-RK3 code, without saying which
        // limiter or normalisation; with MC slopes we measure 1.1e-4 (mean) = 3.4e-4 (integral).
        CHECK(e < 4.3e-4);
      }
      if (n == 2400 && t == 0.01) CHECK(order(previous, e) >= 1.9);
      previous = e;
    }
    for (const char* lim : {"minmod", "van_leer"}) {
      GridSolverOptions o;
      o.cells = 1200;
      o.x_lo = -1.5;
      o.x_hi = 1.5;
      o.left = o.right = Boundary::Periodic;
      o.limiter = lim;
      const double e = l1_against(solve_on_grid(o, kPulseGas, pulse, t), &GridSolution::p, ref, &PrimitiveState::p);
      std::printf("pulse t = %.2f  N =  1200  limiter %-8s L1(P) = %.4e\n", t, lim, e);
      // Both are more diffusive than MC at extrema; within a factor 5 of it.
      CHECK(e < 5.0 * (t == 0.01 ? 1.13e-4 : 1.65e-3));
    }
  }
}
