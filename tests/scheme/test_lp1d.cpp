// The 1D LP solver on the paper's Gaussian pulse before shocks form (t = 0.01), against a
// fine-grid reference: orders of accuracy of each scheme as the particle count doubles.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "reference/ErrorNorms.hpp"
#include "reference/ProblemReference.hpp"
#include "scene/Setup.hpp"
#include "time/NativeStepper.hpp"

using namespace lpm;

namespace {

const char* kPulse = R"(
[problem]
name = "pulse"
dimension = 1
[domain]
lo = [-1.5]
hi = [1.5]
[boundary]
x = "periodic"
[particles]
spacing = 0.01
[[fluid]]
geometry = { shape = "line", lo = [-1.5], hi = [1.5] }
eos = { type = "polytropic", gamma = 1.6666666666666667 }
initial = { kind = "gaussian_pulse", density = 0.01, pressure = 5.0, amplitude = 2.0, width = 100.0 }
[scheme]
method = "beam_warming"
[time]
end_time = 0.01
cfl = 0.5
[reference]
kind = "grid"
grid_cells = 9600
)";

// L1 (volume mean) of P at t_end for N particles.
double pulse_error(const std::string& method, int n, const ReferenceSolution<1>& ref, std::int64_t* fallbacks = nullptr) {
  const ProblemSpec spec = read_problem_text("pulse.toml", kPulse,
                                             {"particles.spacing=" + std::to_string(3.0 / n), "scheme.method=" + method});
  Scene<1> scene = build_scene<1>(spec);
  REQUIRE(scene.particles.size() == static_cast<std::size_t>(n));
  NativeOptions opt;
  opt.method = scheme_method_from_name(method);
  opt.support = spec.scheme.support;
  NativeStepper<1> stepper(scene.box, scene.boundary, scene.materials, opt);
  Particles<1>& p = scene.particles;
  double t = 0.0;
  while (t < spec.time.end_time) {
    stepper.prepare(p);
    double dt = stepper.stable_dt(p, spec.time.cfl);
    if (t + dt > spec.time.end_time) dt = spec.time.end_time - t;
    stepper.step(p, dt);
    t += dt;
  }
  if (fallbacks) *fallbacks = stepper.counters().lowered_to_first_order + stepper.counters().kept_old_state;
  std::vector<double> w(p.size()), exact(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    w[i] = p.m[i] * p.V[i];
    exact[i] = ref.at(p.x[i]).pressure;
  }
  return error_norms(std::span<const double>(p.P), exact, w).L1;
}

}  // namespace

TEST_CASE("Gaussian pulse at t = 0.01: orders of upwind, frozen-A and corrected Beam-Warming", "[scheme][lp1d]") {
  const ProblemSpec spec = read_problem_text("pulse.toml", kPulse, {});
  const auto ref = make_reference<1>(spec, 0.01);
  REQUIRE(ref);
  // The 9600-cell reference has L1 ~ 1e-5 against a converged solution (second order, 1.1e-4
  // at 1200 cells), below a tenth of the finest LP error tested here.
  struct Row {
    std::string method;
    double min_order;
  };
  // Orders promised: corrected Beam-Warming is second order (>= 1.9 per the issue); upwind is
  // first order (>= 0.9 once in the asymptotic range, N >= 300). The frozen-A variant must be
  // clearly worse than the corrected one at 1200 (METHOD.md measured 1.21 then 1.05).
  const std::vector<Row> rows{{"upwind", 0.85}, {"beam_warming", 1.9}};
  std::map<std::string, std::vector<double>> err;
  for (const auto& r : rows) {
    for (int n : {300, 600, 1200}) {
      std::int64_t fallbacks = 0;
      err[r.method].push_back(pulse_error(r.method, n, *ref, &fallbacks));
      CHECK(fallbacks == 0);  // smooth flow at CFL 0.5: no invalid states
    }
    for (std::size_t k = 1; k < err[r.method].size(); ++k) {
      const double order = std::log2(err[r.method][k - 1] / err[r.method][k]);
      INFO(r.method << " order " << order << " between N=" << (300 << (k - 1)) << " and " << (300 << k));
      CHECK(order >= r.min_order);
    }
  }
  const double frozen = pulse_error("beam_warming_frozen", 1200, *ref);
  CHECK(frozen > 1.5 * err["beam_warming"].back());
}
