// Largest stable CFL number of every scheme, found by bisection over (0, 1], on the paper's
// Gaussian pulse through its shocks (t = 0.04), on Sod with the conservative form, and on the
// coarse 2D liquid disk. "Stable": the run finishes with every state finite and valid, no
// particle kept its old state, and the solution did not grow (the bound stated per problem).
#include <catch2/catch.hpp>

#include <cstdio>
#include <functional>

#include <fmt/format.h>

#include "StabilityRuns.hpp"

using namespace lpm;
using namespace lpm::stability;

namespace {

// Bisection for the largest CFL in (0, 1] at which `stable` holds, to 1/64: 1 if it holds at 1.
// Requires stability at 0.1 (the scheme must be stable somewhere for the limit to mean anything).
double largest_stable_cfl(const std::function<bool(double)>& stable) {
  if (stable(1.0)) return 1.0;
  REQUIRE(stable(0.1));
  double lo = 0.1, hi = 1.0;
  while (hi - lo > 1.0 / 64) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

// The pulse at N = 300 to t = 0.04 (both shocks formed at about t = 0.03). The reference is the
// grid solver at 4096 cells (its TV of P converges to 1e-3 between 4096 and 19200 cells).
ProblemSpec pulse(const std::vector<std::string>& extra) {
  std::vector<std::string> o{"particles.spacing=0.01", "time.end_time=0.04", "output.times=[0.04]",
                             "reference.grid_cells=4096"};
  o.insert(o.end(), extra.begin(), extra.end());
  return problem("gaussian_pulse_1d.toml", o);
}

double pulse_reference_tv() {
  const ProblemSpec spec = pulse({"scheme.method=upwind"});
  const auto ref = make_reference<1>(spec, 0.04);
  REQUIRE(ref);
  return reference_total_variation(*ref, -1.5, 1.5, 4096);
}

// Growth bound on the pulse: TV(P) <= 2 TV_ref. Smeared shocks have less TV than the reference
// and the unlimited Beam-Warming oscillations at the shocks add 25-50 % (measured below the
// limit); a run past its limit grows exponentially (TV 1e2 ... 1e299), so the factor 2 separates
// the two with room on both sides and the limits found do not move with it.
constexpr double kTvFactor = 2.0;

}  // namespace

// Measured limits (N = 300, bisection to 1/64): upwind 1 (TV/TV_ref 0.88), beam_warming 0.859
// (TV/TV_ref 1.24 at CFL 0.1, 1.43 at 0.55, 1.80 at 0.859, 2.2 at 0.873, 14.5 with invalid states at
// 1), limited 1 (TV/TV_ref 1.61). Criteria: each limit at or above a floor 0.02 below the
// measurement (one bisection step, 1/64).
TEST_CASE("CFL limits on the Gaussian pulse through its shocks: native schemes", "[stability][cfl]") {
  const double tv_ref = pulse_reference_tv();
  struct Case {
    const char* method;
    double floor;
  };
  for (const Case c : {Case{"upwind", 0.98}, Case{"beam_warming", 0.84}, Case{"beam_warming_limited", 0.98}}) {
    const ProblemSpec spec = pulse({fmt::format("scheme.method={}", c.method)});
    double tv_at_limit = 0.0;
    const double limit = largest_stable_cfl([&](double cfl) {
      const RunResult<1> r = run_native<1>(spec, cfl);
      const double tv = r.valid ? total_variation(r.scene.particles, true) : 1e300;
      const bool stable = r.ok() && r.t >= 0.04 * (1 - 1e-12) && tv <= kTvFactor * tv_ref;
      std::printf("  pulse %-22s cfl %.4f  steps %4ld  TV/TV_ref %.3g  lowered %lld kept %lld -> %s\n", c.method, cfl,
                  r.steps, tv / tv_ref, static_cast<long long>(r.lowered), static_cast<long long>(r.kept),
                  stable ? "stable" : "unstable");
      if (stable) tv_at_limit = std::max(tv_at_limit, tv / tv_ref);
      return stable;
    });
    std::printf("pulse %-22s largest stable CFL %.4f (TV/TV_ref %.3f, TV_ref %.4f)\n", c.method, limit, tv_at_limit, tv_ref);
    INFO(c.method << " largest stable CFL " << limit);
    CHECK(limit >= c.floor);
  }
}

// Measured limits: SSP-RK3 with spatial order 1: 1 (TV/TV_ref 0.51), order 2: 0.803 (TV/TV_ref
// 1.17 at CFL 0.55, 1.88 at 0.803; 0.817 and 0.831 unstable), order 3 (upwind-biased): 1;
// RK4 order 2: 0.859 (TV/TV_ref 1.25; invalid stage states at 1), order 3: 1. Floors 0.02 below.
TEST_CASE("CFL limits on the Gaussian pulse through its shocks: ARKODE fixed CFL steps", "[stability][cfl][arkode][slow]") {
  const double tv_ref = pulse_reference_tv();
  struct Case {
    const char* table;
    int order;
    double floor;
  };
  for (const Case c : {Case{"SSP_RK3", 1, 0.98}, Case{"SSP_RK3", 2, 0.78}, Case{"SSP_RK3", 3, 0.98}, Case{"RK4", 2, 0.84},
                       Case{"RK4", 3, 0.98}}) {
    const ProblemSpec spec =
        pulse({"scheme.method=upwind", "time.integrator=arkode", fmt::format("scheme.order={}", c.order)});
    const double limit = largest_stable_cfl([&](double cfl) {
      const ArkodeRun<1> r = run_arkode<1>(spec, c.table, cfl);
      const double tv = r.result.ok() && all_valid(r.scene.particles, r.scene.materials)
                            ? total_variation(r.scene.particles, true)
                            : 1e300;
      const bool stable = r.ok() && tv <= kTvFactor * tv_ref;
      std::printf("  pulse arkode %-8s order %d cfl %.4f  steps %5ld  TV/TV_ref %.3g  recoveries %ld -> %s\n", c.table,
                  c.order, cfl, r.stats.steps, tv / tv_ref, r.stats.rhs_recoveries, stable ? "stable" : "unstable");
      return stable;
    });
    std::printf("pulse arkode %-8s order %d largest stable CFL %.4f\n", c.table, c.order, limit);
    INFO(c.table << " order " << c.order << " largest stable CFL " << limit);
    CHECK(limit >= c.floor);
  }
}

// The paper's liquid disk (stiffened gas, free surface) at spacing 0.1 (361 particles) to
// t = 0.04, four crossings. Growth bound: |P| <= 1500 at every step, 1.5 times the initial peak
// of 1000 (the stable runs stay below 1000 after the first steps: the pulse spreads and the
// reflections from the free surface are tensions of at most a few hundred).
TEST_CASE("CFL limits on the coarse 2D liquid disk: native schemes", "[stability][cfl][disk]") {
  const std::pair<const char*, const char*> cases[] = {{"particle", "upwind"},
                                                       {"particle", "beam_warming"},
                                                       {"particle", "beam_warming_limited"},
                                                       {"conservative", "upwind"},
                                                       {"conservative", "beam_warming_limited"}};
  for (const auto& [form, scheme] : cases) {
    const std::string method = fmt::format("{} {}", form, scheme);
    const ProblemSpec spec = problem("liquid_disk_2d.toml", {"particles.spacing=0.1", fmt::format("scheme.form={}", form),
                                                             fmt::format("scheme.method={}", scheme)});
    const double limit = largest_stable_cfl([&](double cfl) {
      double peak = 0.0;
      const RunResult<2> r = run_native<2>(spec, cfl, {}, [&](const Particles<2>& p) {
        for (double P : p.P) peak = std::max(peak, std::abs(P));
      });
      const bool stable = r.ok() && r.t >= spec.time.end_time * (1 - 1e-12) && peak <= 1500.0;
      std::printf("  disk %-34s cfl %.4f  steps %4ld  max |P| %.4g  lowered %lld kept %lld -> %s\n", method.c_str(), cfl,
                  r.steps, peak, static_cast<long long>(r.lowered), static_cast<long long>(r.kept),
                  stable ? "stable" : "unstable");
      return stable;
    });
    std::printf("disk %-34s largest stable CFL %.4f\n", method.c_str(), limit);
    INFO(method << " largest stable CFL " << limit);
    // Measured: particle form 1.0 for all three; pairwise flux form 0.803 (upwind, forward Euler)
    // and 0.873 (limited, SSP-RK2), with its time step from every neighbour pair (not analysed
    // further; problem files use 0.5). Floors one bisection step (1/64) below, rounded down.
    CHECK(limit >= (std::string(form) == "particle" ? 0.97 : 0.78));
  }
}

// Sod (problems/sod_1d.toml, 400 particles, t = 0.2) with the conservative form. The exact P
// profile is monotone, TV_ref = 1 - 0.1 = 0.9; bound TV(P) <= 1.2 TV_ref (the limited scheme's
// overshoots at the shock are a few % of the jump; an unstable run grows without bound).
TEST_CASE("CFL limits of the conservative form on Sod", "[stability][cfl]") {
  for (const char* method : {"upwind", "beam_warming_limited"}) {
    const ProblemSpec spec = problem("sod_1d.toml", {"scheme.form=conservative", fmt::format("scheme.method={}", method)});
    const double limit = largest_stable_cfl([&](double cfl) {
      const RunResult<1> r = run_native<1>(spec, cfl);
      const double tv = r.valid ? total_variation(r.scene.particles, false) : 1e300;
      const bool stable = r.ok() && r.t >= spec.time.end_time * (1 - 1e-12) && tv <= 1.2 * 0.9;
      std::printf("  sod conservative %-22s cfl %.4f  steps %4ld  TV/TV_ref %.4g  lowered %lld kept %lld -> %s\n", method,
                  cfl, r.steps, tv / 0.9, static_cast<long long>(r.lowered), static_cast<long long>(r.kept),
                  stable ? "stable" : "unstable");
      return stable;
    });
    std::printf("sod conservative %-22s largest stable CFL %.4f\n", method, limit);
    INFO(method << " largest stable CFL " << limit);
    CHECK(limit >= 0.98);
  }
}

// time.pair_cfl = "spacing" (scheme/PairwiseFlux.hpp, PairCfl): the 2D and 3D flux form's step
// from the pairs' mean spacing instead of their distance. On Sod 2D (h = 0.01, t = 0.2) the pairs
// across the contact come to 0.28 h, so the distance rule takes about 2.3 times the steps; the
// spacing rule must keep the run stable and its error close. Measured at CFL 0.5: L1(rho)
// 7.606e-3 in 80 steps against 7.597e-3 in 176; stable (valid, error below twice the distance
// rule's) at every CFL up to 1 (39 steps). Floors: half the steps; the error within 5 % of the
// distance rule's (a longer SSP-RK2 step may move it either way; an unstable or crossing run is
// off by 2x and more); the stable CFL at least 0.83, the disk's distance-rule floor (0.78) plus
// the margin this rule must keep over it.
TEST_CASE("CFL limits of the 2D flux form on Sod with time.pair_cfl = spacing", "[stability][cfl]") {
  const std::vector<std::string> base{"particles.spacing=0.01"};
  auto spec_of = [&](const char* rule) {
    std::vector<std::string> o = base;
    o.push_back(fmt::format("time.pair_cfl={}", rule));
    return problem("sod_2d.toml", o);
  };
  const ProblemSpec distance = spec_of("distance"), spacing = spec_of("spacing");
  const RunResult<2> d = run_native<2>(distance, 0.5), s = run_native<2>(spacing, 0.5);
  REQUIRE(d.ok());
  REQUIRE(s.ok());
  const Errors ed = errors<2>(distance, d.scene.particles, d.t), es = errors<2>(spacing, s.scene.particles, s.t);
  std::printf("sod 2D h = 0.01, CFL 0.5: distance %ld steps L1(rho) %.4e; spacing %ld steps L1(rho) %.4e\n", d.steps,
              ed.density, s.steps, es.density);
  CHECK(s.steps * 2 <= d.steps);
  CHECK(es.density <= 1.05 * ed.density);
  const double limit = largest_stable_cfl([&](double cfl) {
    const RunResult<2> r = run_native<2>(spacing, cfl);
    const bool stable = r.ok() && r.t >= spacing.time.end_time * (1 - 1e-12) &&
                        errors<2>(spacing, r.scene.particles, r.t).density <= 2 * ed.density;
    std::printf("  sod 2D spacing rule cfl %.4f  steps %4ld -> %s\n", cfl, r.steps, stable ? "stable" : "unstable");
    return stable;
  });
  std::printf("sod 2D flux form, time.pair_cfl = spacing: largest stable CFL %.4f\n", limit);
  CHECK(limit >= 0.83);
}

// time.pair_step = "hancock" (scheme/PairwiseFlux.hpp, PairStep::Hancock): one face evaluation
// per step at a limited half-step predictor. Measured on Sod 2D (h = 0.01, t = 0.2): L1(rho)
// 7.33e-3, 7.24e-3, 7.13e-3, 7.09e-3 at CFL 0.5, 0.7, 0.9, 1 (SSP-RK2 7.60e-3 ... 7.84e-3):
// stable at every CFL up to 1, its error falling as the CFL number grows, as the 1D Hancock
// step's does. Floor: the same 0.83 as the spacing rule above (the disk's distance-rule floor
// plus a margin), with stability judged against twice the SSP-RK2 error at CFL 0.5.
TEST_CASE("CFL limits of the 2D flux form on Sod with time.pair_step = hancock", "[stability][cfl]") {
  const ProblemSpec ssp = problem("sod_2d.toml", {"particles.spacing=0.01"});
  const ProblemSpec hancock = problem("sod_2d.toml", {"particles.spacing=0.01", "time.pair_step=hancock"});
  const RunResult<2> s = run_native<2>(ssp, 0.5);
  REQUIRE(s.ok());
  const double reference = errors<2>(ssp, s.scene.particles, s.t).density;
  const double limit = largest_stable_cfl([&](double cfl) {
    const RunResult<2> r = run_native<2>(hancock, cfl);
    const bool stable = r.ok() && r.t >= hancock.time.end_time * (1 - 1e-12) &&
                        errors<2>(hancock, r.scene.particles, r.t).density <= 2 * reference;
    std::printf("  sod 2D Hancock step cfl %.4f  steps %4ld -> %s\n", cfl, r.steps, stable ? "stable" : "unstable");
    return stable;
  });
  std::printf("sod 2D flux form, time.pair_step = hancock: largest stable CFL %.4f\n", limit);
  CHECK(limit >= 0.83);
}
