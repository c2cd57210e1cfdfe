#pragma once
// Fixed-step Runge-Kutta loops over SemiDiscretisation::rhs, for the MOL tests: the ARKODE
// wrapper lives elsewhere, and a fixed small step keeps the time error out of the measurements.
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "forms/particle/SemiDiscretisation.hpp"

namespace lpm::test {

enum class Rk { classic4, ssp3 };

// Advances y from 0 to t_end in equal steps no longer than dt_max; throws std::runtime_error
// when an rhs fails.
// `after_rhs` is called after every evaluation (for inspection).
template <int D, class AfterRhs>
void integrate(SemiDiscretisation<D>& sd, std::vector<double>& y, double t_end, double dt_max, Rk rk,
               AfterRhs&& after_rhs) {
  const int steps = static_cast<int>(std::ceil(t_end / dt_max - 1e-9));
  const double dt = t_end / steps;
  const std::size_t m = y.size();
  std::vector<double> k1(m), k2(m), k3(m), k4(m), tmp(m);
  auto f = [&](double t, const std::vector<double>& state, std::vector<double>& out) {
    const int rc = sd.rhs(t, state, out);
    if (rc != 0) throw std::runtime_error("rhs returned " + std::to_string(rc) + " at t = " + std::to_string(t));
    after_rhs(state);
  };
  double t = 0.0;
  for (int s = 0; s < steps; ++s, t += dt) {
    sd.begin_step(y);
    if (rk == Rk::classic4) {
      f(t, y, k1);
      for (std::size_t i = 0; i < m; ++i) tmp[i] = y[i] + 0.5 * dt * k1[i];
      f(t + 0.5 * dt, tmp, k2);
      for (std::size_t i = 0; i < m; ++i) tmp[i] = y[i] + 0.5 * dt * k2[i];
      f(t + 0.5 * dt, tmp, k3);
      for (std::size_t i = 0; i < m; ++i) tmp[i] = y[i] + dt * k3[i];
      f(t + dt, tmp, k4);
      for (std::size_t i = 0; i < m; ++i) y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    } else {  // Shu-Osher SSP-RK3
      f(t, y, k1);
      for (std::size_t i = 0; i < m; ++i) tmp[i] = y[i] + dt * k1[i];
      f(t + dt, tmp, k2);
      for (std::size_t i = 0; i < m; ++i) k3[i] = 0.75 * y[i] + 0.25 * (tmp[i] + dt * k2[i]);
      f(t + 0.5 * dt, k3, k4);
      for (std::size_t i = 0; i < m; ++i) y[i] = y[i] / 3.0 + 2.0 / 3.0 * (k3[i] + dt * k4[i]);
    }
  }
}

template <int D>
void integrate(SemiDiscretisation<D>& sd, std::vector<double>& y, double t_end, double dt_max, Rk rk) {
  integrate(sd, y, t_end, dt_max, rk, [](const std::vector<double>&) {});
}

}  // namespace lpm::test
