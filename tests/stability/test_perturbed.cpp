// Randomly perturbed initial particles (particles.perturbation = 0.1 and 0.3 of the spacing) on
// the linear sound wave in 1D and 2D, Beam-Warming and limited Beam-Warming: the runs stay valid,
// the error stays within a stated factor of the unperturbed run, and the order over one doubling
// is reported (and bounded below).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "StabilityRuns.hpp"

using namespace lpm;
using namespace lpm::stability;

namespace {

template <int D>
double wave_error(const char* method, double spacing, double perturbation, bool& ok) {
  const ProblemSpec spec = problem(D == 1 ? "sound_wave_1d.toml" : "sound_wave_2d.toml",
                                   {fmt::format("scheme.method={}", method), fmt::format("particles.spacing={}", spacing),
                                    fmt::format("particles.perturbation={}", perturbation)});
  const RunResult<D> r = run_native<D>(spec, 0.5);
  ok = r.ok() && r.lowered == 0 && r.t >= spec.time.end_time * (1 - 1e-12);
  // The wave's pressure amplitude is gamma P0 (delta rho / rho) = 1.4e-6: errors relative to it.
  return ok ? errors<D>(spec, r.scene.particles, r.t).pressure / 1.4e-6 : 1e300;
}

struct Case {
  const char* method;
  double coarse, fine;  // spacings
  double factor;        // largest error ratio perturbed / unperturbed allowed at 0.3
  double min_order;     // smallest order allowed over the doubling at 0.3
};

template <int D>
void check_perturbed(const Case& c) {
  double e0[2], e[2][2];
  bool ok = true;
  for (int level = 0; level < 2; ++level) {
    const double h = level == 0 ? c.coarse : c.fine;
    e0[level] = wave_error<D>(c.method, h, 0.0, ok);
    REQUIRE(ok);
    for (int k = 0; k < 2; ++k) {
      e[k][level] = wave_error<D>(c.method, h, k == 0 ? 0.1 : 0.3, ok);
      INFO(D << "D " << c.method << " h " << h << " perturbation " << (k == 0 ? 0.1 : 0.3));
      CHECK(ok);
    }
  }
  const double order0 = std::log2(e0[0] / e0[1]);
  for (int k = 0; k < 2; ++k) {
    const double order = std::log2(e[k][0] / e[k][1]);
    const double perturbation = k == 0 ? 0.1 : 0.3;
    std::printf("perturbed %dD %-22s perturbation %.1f: rel L1(P) %.3e -> %.3e (order %.2f); unperturbed %.3e -> %.3e "
                "(order %.2f); ratios %.2f %.2f\n",
                D, c.method, perturbation, e[k][0], e[k][1], order, e0[0], e0[1], order0, e[k][0] / e0[0],
                e[k][1] / e0[1]);
    INFO(D << "D " << c.method << " perturbation " << perturbation << " order " << order);
    CHECK(e[k][0] <= c.factor * e0[0]);
    CHECK(e[k][1] <= c.factor * e0[1]);
    CHECK(order >= c.min_order);
  }
}

}  // namespace

// Measured (seed 1), error / unperturbed error at the two resolutions and order over the doubling:
//   1D (50 -> 100 particles) beam_warming: 0.1: 1.20, 1.26, order 1.93; 0.3: 1.70, 1.88, order 1.86
//                                          (unperturbed order 2.00)
//      limited:                            0.1: 1.23, 1.22, order 1.99; 0.3: 1.71, 1.90, order 1.82
//   2D (20x5 -> 40x10) beam_warming:       0.1: 1.18, 1.20, order 1.99; 0.3: 1.42, 1.61, order 1.84
//      limited:                            0.1: 1.26, 1.16, order 1.58; 0.3: 1.44, 1.61, order 1.31
//                                          (unperturbed order 1.46: the limiter still clips the
//                                          coarse wave's extrema)
// Criteria: valid runs without any fallback; error at most 2.5 times the unperturbed one (the
// largest ratio 1.90 plus a margin for the seed: the perturbation is random); order at least
// 1.6 (Beam-Warming) and 1.1 (2D limited, 0.2 below its unperturbed order).
TEST_CASE("Perturbed lattices: linear sound wave in 1D", "[stability][perturbed]") {
  check_perturbed<1>(Case{"beam_warming", 0.02, 0.01, 2.5, 1.6});
  check_perturbed<1>(Case{"beam_warming_limited", 0.02, 0.01, 2.5, 1.6});
}

TEST_CASE("Perturbed lattices: linear sound wave in 2D", "[stability][perturbed][slow]") {
  check_perturbed<2>(Case{"beam_warming", 0.05, 0.025, 2.5, 1.6});
  check_perturbed<2>(Case{"beam_warming_limited", 0.05, 0.025, 2.5, 1.1});
}
