#pragma once
// The native time loop of the tests: neighbours and operators, the CFL step (the last one shortened
// to land on t_end), and a callback after every step for what a test records.
#include <algorithm>

#include "time/NativeStepper.hpp"

namespace lpm::test {

struct NoInspection {
  template <class... Args>
  void operator()(Args&&...) const {}
};

// Advances p from t = 0 to t_end; after_step(p, dt, t) sees every step (t after it).
template <int D, class AfterStep = NoInspection>
void step_to(NativeStepper<D>& stepper, Particles<D>& p, double t_end, double cfl, AfterStep&& after_step = {}) {
  double t = 0.0;
  while (t < t_end) {
    stepper.prepare(p);
    const double dt = std::min(stepper.stable_dt(p, cfl), t_end - t);
    stepper.step(p, dt);
    t += dt;
    after_step(p, dt, t);
  }
}

// Advances p by `steps` CFL steps.
template <int D>
void step_n(NativeStepper<D>& stepper, Particles<D>& p, int steps, double cfl) {
  for (int s = 0; s < steps; ++s) {
    stepper.prepare(p);
    stepper.step(p, stepper.stable_dt(p, cfl));
  }
}

}  // namespace lpm::test
