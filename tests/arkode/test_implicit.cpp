// The implicit ARKODE stepper (time.stepper = "ark_implicit", time/Arkode.hpp): DIRK tables on
// Newton with KLU on the forms' coloured FD Jacobian, or matrix-free SPGMR.
//  - the DIRK tables reach their order in time on the Gaussian pulse (1D conservative form, order
//    2 Beam-Warming slopes: smooth before the waves steepen), the error measured against an
//    8th-order explicit run at a step 16 times smaller than the finest (time error only);
//  - on a stiff liquid (stiffened gas, Pinf 1e3 ... 1e7) steps of 8 explicit CFL bounds stay
//    valid and match the explicit run;
//  - KLU and SPGMR agree to the Newton tolerance;
//  - the integrator refuses bad implicit options.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <sundials/sundials_version.h>

#include "../support/FormRuns.hpp"
#include "app/Run.hpp"
#include "forms/Registry.hpp"
#include "scene/Setup.hpp"
#include "time/Arkode.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

ProblemSpec problem(const std::string& file, const std::vector<std::string>& overrides) {
  return read_problem(std::string(LPM_PROBLEMS_DIR) + "/" + file, overrides);
}

// The pulse on 120 particles, order 2 unlimited: the conservative form's Beam-Warming slopes, or
// the particle form's one-sided WLS derivatives.
ProblemSpec pulse(double t_end, const char* form = "conservative") {
  return problem("gaussian_pulse_1d.toml",
                 {"particles.spacing=0.025", fmt::format("scheme.form=\"{}\"", form), "scheme.method=\"beam_warming\"",
                  "time.integrator=\"arkode\"", fmt::format("time.end_time={:.17g}", t_end),
                  fmt::format("output.times=[{:.17g}]", t_end)});
}

struct Result {
  std::vector<double> y;
  FormRun run;
};

// spec's form integrated to its end time with `o` (cfl > 0: cfl_fixed at that CFL number).
Result integrate(const ProblemSpec& spec, ArkodeOptions o, double cfl, double speed) {
  Scene<1> scene = build_scene<1>(spec);
  FormOptions fo = form_options(spec);
  const std::unique_ptr<Form<1>> form = make_form<1>(fo, scene.box, scene.boundary, scene.materials, scene.particles);
  o.record_history = false;
  Particles<1> p = scene.particles;
  Result r;
  r.run = integrate_form<1>(*form, p, spec.time.end_time, o, cfl, speed);
  r.y = r.run.y;
  return r;
}

ArkodeOptions implicit_options(const std::string& table, const std::string& solver, double dt) {
  ArkodeOptions o;
  o.stepper = "ark_implicit";
  o.implicit_table = table;
  o.linear_solver = solver;
  if (dt > 0.0) o.fixed_dt = dt;
  else o.cfl_fixed = true;
  // The Newton iteration's tolerance (fixed steps use rtol, atol for it only): far below the
  // time errors measured.
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.max_newton_iterations = 10;  // fixed steps: a Newton failure would end the run
  return o;
}

// max |a - b| over the velocities (values n .. 2n of the 1D conservative state).
double velocity_difference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size() / 4;
  double d = 0.0;
  for (std::size_t i = n; i < 2 * n; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// mean |a - b| over the velocities of the 1D conservative state, as a fraction of max |a|.
double mean_velocity_change(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size() / 4;
  double sum = 0.0, amp = 0.0;
  for (std::size_t k = n; k < 2 * n; ++k) {
    sum += std::abs(a[k] - b[k]);
    amp = std::max(amp, std::abs(a[k]));
  }
  return sum / static_cast<double>(n) / amp;
}

}  // namespace

TEST_CASE("the DIRK tables reach their order in time on the Gaussian pulse", "[arkode][implicit]") {
  const double T = 0.004;  // about 9 explicit CFL-0.5 steps; the waves steepen into shocks by 0.03
  // The particle form: its rates are smooth in the state while the flow is subsonic (each wave's
  // upwind side is fixed). The conservative form's two-shock impedances have a kink where a face
  // turns from compression to expansion (max(0, u_l - u*)), which floors a 4th-order table's error
  // near 1e-6 (docs/implicit.md); its orders 2 and 3 are checked there too.
  const char* form = GENERATE("particle", "conservative");
  const ProblemSpec spec = pulse(T, form);
  const double c = 29.0;   // sound speed of the pulse's background, sqrt(5/3 * 5 / 0.01)
  ArkodeOptions ref;
  ref.table = "VERNER_8_5_6";
  ref.fixed_dt = T / 1024.0;
  const Result reference = integrate(spec, ref, 0.0, c);
  REQUIRE(reference.run.result.ok());
  struct Case {
    const char* table;
    int order;
  };
  std::vector<Case> cases{{"SDIRK_2_1_2", 2}, {"ARK324L2SA_DIRK_4_2_3", 3}};
  if (std::string(form) == "particle") cases.push_back({"SDIRK_5_3_4", 4});
  for (const Case k : cases) {
    std::vector<double> err;
    for (const int steps : {8, 16, 32, 64}) {
      const Result r = integrate(spec, implicit_options(k.table, "klu", T / steps), 0.0, c);
      INFO(r.run.result.message);
      REQUIRE(r.run.result.ok());
      CHECK(r.run.stats.steps == steps);
      err.push_back(velocity_difference(r.y, reference.y));
      std::printf("%-12s %-22s %2d steps: max |u - u_ref| %.3e, Newton %ld, Jacobians %ld, setups %ld\n", form, k.table, steps,
                  err.back(), r.run.stats.newton_iterations, r.run.stats.jacobian_evaluations,
                  r.run.stats.linear_setups);
    }
    const double p1 = std::log2(err[1] / err[2]), p2 = std::log2(err[2] / err[3]);
    std::printf("%-12s %-22s observed orders %.2f %.2f %.2f (table order %d)\n", form, k.table, std::log2(err[0] / err[1]), p1,
                p2, k.order);
    INFO(k.table << " errors " << err[0] << " " << err[1] << " " << err[2] << " " << err[3]);
    CHECK(p2 >= k.order - 0.3);
    CHECK(p2 <= k.order + 0.7);
  }
}

// ark_imex: the positions' rates explicit (the ERK half of an ARK pair), the acoustic exchange
// implicit (its DIRK half). The pairs reach their order on the pulse (particle form, whose rates
// depend on the positions through the WLS operators, so the split is a real one).
TEST_CASE("the ARK IMEX pairs reach their order in time on the Gaussian pulse", "[arkode][implicit][imex]") {
  const double T = 0.004;
  const ProblemSpec spec = pulse(T, "particle");
  ArkodeOptions ref;
  ref.table = "VERNER_8_5_6";
  ref.fixed_dt = T / 1024.0;
  const Result reference = integrate(spec, ref, 0.0, 29.0);
  REQUIRE(reference.run.result.ok());
  struct Case {
    const char* erk;
    const char* dirk;
    int order;
  };
  for (const Case k : {Case{"ARK324L2SA_ERK_4_2_3", "ARK324L2SA_DIRK_4_2_3", 3},
                       Case{"ARK436L2SA_ERK_6_3_4", "ARK436L2SA_DIRK_6_3_4", 4}}) {
    REQUIRE(imex_pair(k.erk, k.dirk));
    std::vector<double> err;
    for (const int steps : {8, 16, 32, 64}) {
      ArkodeOptions o = implicit_options(k.dirk, "klu", T / steps);
      o.stepper = "ark_imex";
      o.table = k.erk;
      const Result r = integrate(spec, o, 0.0, 29.0);
      INFO(r.run.result.message);
      REQUIRE(r.run.result.ok());
      err.push_back(velocity_difference(r.y, reference.y));
      std::printf("imex %-22s %2d steps: max |u - u_ref| %.3e, rhs %ld, Newton %ld\n", k.dirk, steps, err.back(),
                  r.run.stats.rhs_evaluations, r.run.stats.newton_iterations);
    }
    const double p1 = std::log2(err[1] / err[2]), p2 = std::log2(err[2] / err[3]);
    std::printf("imex %-22s observed orders %.2f %.2f %.2f (pair order %d)\n", k.dirk, std::log2(err[0] / err[1]), p1,
                p2, k.order);
    INFO(k.dirk << " errors " << err[0] << " " << err[1] << " " << err[2] << " " << err[3]);
    CHECK(p2 >= k.order - 0.3);
    CHECK(p2 <= k.order + 0.7);
  }
  CHECK_FALSE(imex_pair("SSP_RK3", "ARK324L2SA_DIRK_4_2_3"));
  CHECK(imex_partner("ARK548L2SA_DIRK_8_4_5") == "ARK548L2SA_ERK_8_4_5");
}

TEST_CASE("KLU and SPGMR give the same answer to the Newton tolerance", "[arkode][implicit]") {
  // The particle form: smooth rates. In the conservative form the two-shock impedances'
  // max(0, u_l - u*) makes ARKODE's difference-quotient J v nonlinear in v at faces without
  // compression (the whole background): GMRES then solves the wrong system, and SPGMR's answer
  // stayed 5e-5 ... 6e-4 (relative) from KLU's whatever the tolerance (docs/implicit.md).
  const double T = 0.004;
  const ProblemSpec spec = pulse(T, "particle");
  const ArkodeOptions klu = implicit_options("ARK324L2SA_DIRK_4_2_3", "klu", T / 8);
  const ArkodeOptions gmres = implicit_options("ARK324L2SA_DIRK_4_2_3", "spgmr", T / 8);
  const Result a = integrate(spec, klu, 0.0, 29.0), b = integrate(spec, gmres, 0.0, 29.0);
  REQUIRE(a.run.result.ok());
  REQUIRE(b.run.result.ok());
  // In the norm Newton's test uses (weights 1 / (rtol |y| + atol)): each run's stages stop within
  // about 1 of their solutions (WRMS, Newton coefficient 0.1), so the runs differ by a few units at
  // most (measured: 0.58).
  double worst = 0.0;
  for (std::size_t i = 0; i < a.y.size(); ++i)
    worst = std::max(worst, std::abs(a.y[i] - b.y[i]) / (klu.rtol * std::abs(a.y[i]) + klu.atol));
  std::printf("KLU vs SPGMR: max |dy| / (rtol |y| + atol) = %.3g; Newton %ld / %ld, linear iterations %ld, linear "
              "convergence failures %ld\n",
              worst, a.run.stats.newton_iterations, b.run.stats.newton_iterations, b.run.stats.linear_iterations,
              b.run.stats.linear_convergence_failures);
  const std::size_t n = a.y.size() / 4;
  for (int blk = 0; blk < 4; ++blk) {
    double d = 0.0, change = 0.0;
    for (std::size_t i = blk * n; i < (blk + 1) * n; ++i) {
      d = std::max(d, std::abs(a.y[i] - b.y[i]));
      change = std::max(change, std::abs(a.y[i] - a.run.y0[i]));
    }
    std::printf("  block %d: max |klu - spgmr| %.3e, max change over the run %.3e\n", blk, d, change);
  }
  CHECK(worst <= 4.0);
  CHECK(a.run.stats.jacobian_evaluations > 0);
  CHECK(a.run.stats.fill >= 1.0);
  CHECK(b.run.stats.linear_iterations > 0);
  CHECK(b.run.stats.jacobian_evaluations == 0);
}

TEST_CASE("a stiff liquid at 8 explicit CFL bounds per step stays valid and matches the explicit run",
          "[arkode][implicit][stiff]") {
  // The stiffened-gas pulse of tests/stability/test_extremes.cpp (amplitude 1 on P0 = 1, rho = 1,
  // gamma 4.4), 300 particles, wider (width 25: 28 particles between the half-maximum points),
  // until each half has travelled 0.25 (t = 0.25 / c0): the same steps and profile whatever Pinf.
  for (const double Pinf : {1e3, 1e5, 1e7}) {
    const double gamma = 4.4, c0 = std::sqrt(gamma * (1.0 + Pinf)), t = 0.25 / c0;
    const ProblemSpec spec = problem(
        "gaussian_pulse_1d.toml",
        {"particles.spacing=0.01", "scheme.form=\"conservative\"", "scheme.method=\"beam_warming\"",
         "time.integrator=\"arkode\"",
         fmt::format("fluid.0.eos={{type=\"stiffened_gas\",gamma={},Pinf={}}}", gamma, Pinf),
         "fluid.0.initial.density=1.0", "fluid.0.initial.pressure=1.0", "fluid.0.initial.amplitude=1.0",
         "fluid.0.initial.width=25.0", fmt::format("time.end_time={:.17g}", t),
         fmt::format("output.times=[{:.17g}]", t)});
    ArkodeOptions ex;
    ex.cfl_fixed = true;
    const Result e = integrate(spec, ex, 0.5, c0);
    ArkodeOptions im = implicit_options("ARK324L2SA_DIRK_4_2_3", "klu", 0.0);
    im.rtol = 1e-8;
    im.atol = 1e-8;
    const Result i = integrate(spec, im, 4.0, c0);  // stable_dt at CFL 4 = 8 times the explicit steps
    ArkodeOptions mx = im;
    mx.stepper = "ark_imex";
    mx.table = "ARK324L2SA_ERK_4_2_3";
    const Result x = integrate(spec, mx, 4.0, c0);
    REQUIRE(e.run.result.ok());
    REQUIRE(i.run.result.ok());
    REQUIRE(x.run.result.ok());
    // The velocities (0 at the start), as a fraction of the explicit run's largest.
    const double du = mean_velocity_change(e.y, i.y);
    double dx = 0.0;  // IMEX against DIRK: the same implicit table; here f does not read positions
    for (std::size_t k = 0; k < e.y.size(); ++k) dx = std::max(dx, std::abs(x.y[k] - i.y[k]) / (std::abs(i.y[k]) + 1.0));
    std::printf("stiff pulse Pinf %.0e: explicit %ld steps, implicit %ld steps (Newton %ld, Jacobians %ld, KLU %.3f s, "
                "fill %.2f); mean |du| / max |u| %.3e\n",
                Pinf, e.run.stats.steps, i.run.stats.steps, i.run.stats.newton_iterations,
                i.run.stats.jacobian_evaluations, i.run.stats.factorisation_seconds, i.run.stats.fill, du);
    CHECK(i.run.stats.steps * 7 <= e.run.stats.steps);
    CHECK(i.run.counters.invalid_returns == 0);
    // The pulse at 8 CFL bounds per step (3rd-order DIRK) differs from the explicit run by less
    // than 0.2 % of the largest velocity on average over the tube (measured 5.6e-4 at every Pinf).
    CHECK(du < 2e-3);
    // The conservative form's rates read no positions, so the (u, V, E) stages of IMEX and DIRK
    // solve the same equations, and x_{n+1} = x_n + h sum b_j x'(Z_j) with the pair's common b
    // in both. SUNDIALS 6.4 takes the same operations in both: the runs agree to round-off
    // (measured: to the bit). 7.x orders the stage sums of the two steppers differently, so each
    // run is its own Newton solution of the same stages, and they agree to Newton's tolerance
    // (rtol = atol = 1e-8 above; measured 4e-12 ... 2.6e-10).
    std::printf("  IMEX against DIRK: max |dy| / (|y| + 1) %.3e, IMEX %ld steps\n", dx, x.run.stats.steps);
    CHECK(x.run.stats.steps == i.run.stats.steps);
    int major = 0, minor = 0, patch = 0;
    char label[16];
    REQUIRE(SUNDIALSGetVersionNumber(&major, &minor, &patch, label, sizeof label) == 0);  // the library run
    CHECK(dx < (major < 7 ? 1e-12 : 1e-8));
  }
}

TEST_CASE("the implicit integrator refuses bad options", "[arkode][implicit]") {
  OdeSystem sys;
  sys.size = 1;
  sys.rhs = [](double, std::span<const double> y, std::span<double> f) {
    f[0] = -y[0];
    return 0;
  };
  const std::vector<double> y0{1.0};
  auto message = [&](const ArkodeOptions& o) {
    try {
      ArkodeIntegrator integrator(sys, y0, 0.0, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ArkodeOptions o;
  o.stepper = "ark_implicit";
  o.fixed_dt = 0.1;
  o.implicit_table = "NOT_A_TABLE";
  CHECK_THAT(message(o), Catch::Contains("unknown implicit table 'NOT_A_TABLE'"));
  o.implicit_table = "SDIRK_2_1_2";
  o.linear_solver = "lu";
  CHECK_THAT(message(o), Catch::Contains("unknown linear solver 'lu'"));
  o.linear_solver = "klu";
  CHECK_THAT(message(o), Catch::Contains("klu needs the system's jacobian"));
  o.linear_solver = "spgmr";
  CHECK(message(o).empty());
}

TEST_CASE("every 6.4.1 DIRK table is listed with its orders", "[arkode][implicit]") {
  CHECK(arkode_implicit_table_names().size() == 23);
  const ArkodeTableInfo* t = find_arkode_implicit_table("SDIRK_2_1_2");
  REQUIRE(t);
  CHECK(t->order == 2);
  CHECK(t->embedded_order == 1);
  CHECK(t->stages == 2);
  const ArkodeTableInfo* k = find_arkode_implicit_table("KVAERNO_7_4_5");
  REQUIRE(k);
  CHECK(k->order == 5);
  CHECK(k->stages == 7);
}

// A moving flow rebuilds the particle form's neighbour lists, so the rate pattern changes and KLU
// is re-initialised (SUNLinSol_KLUReInit) mid-run: Sod with adaptive implicit steps (fixed steps
// of CFL 2 fail in the first step at the discontinuity: Newton does not converge on the jump).
TEST_CASE("the KLU path follows rate-pattern changes (Sod, particle form, adaptive DIRK)", "[arkode][implicit]") {
  const ProblemSpec spec = problem("sod_1d.toml", {"particles.spacing=0.01", "scheme.form=\"particle\"",
                                                   "time.integrator=\"arkode\""});
  ArkodeOptions ex;
  ex.cfl_fixed = true;
  const Result e = integrate(spec, ex, 0.5, 1.2);
  ArkodeOptions im;
  im.stepper = "ark_implicit";
  im.rtol = 1e-4;
  im.atol = 1e-6;
  im.max_newton_iterations = 10;
  const Result i = integrate(spec, im, 0.0, 1.2);
  INFO(i.run.result.message);
  REQUIRE(e.run.result.ok());
  REQUIRE(i.run.result.ok());
  const double du = mean_velocity_change(e.y, i.y);
  std::printf("Sod implicit: %ld steps (explicit %ld), pattern changes %ld, Jacobians %ld, mean |du| / max |u| %.3e\n",
              i.run.stats.steps, e.run.stats.steps, i.run.stats.pattern_changes, i.run.stats.jacobian_evaluations,
              du);
  CHECK(i.run.stats.pattern_changes >= 2);
  CHECK(i.run.counters.list_builds >= 2);
  CHECK(du < 5e-3);  // measured 3.5e-4 (90 implicit steps, 50 explicit)
}
