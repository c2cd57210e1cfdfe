// ArkodeIntegrator on a smooth linear ODE with a known solution: y = Q z, Q a Householder
// reflection coupling every component, z = two harmonic oscillators (omega = 1, 2) and a damped
// mode driven by cos(3t), so the problem is non-autonomous and every stage node c_i matters.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "time/Arkode.hpp"

namespace {

using lpm::ArkodeIntegrator;
using lpm::ArkodeOptions;
using lpm::OdeSystem;

constexpr std::size_t n = 5;
using State = std::array<double, n>;

// Q = I - 2 v v^T / |v|^2 is symmetric and its own inverse.
State reflect(std::span<const double> x) {
  constexpr State v{1.0, -2.0, 0.5, 1.5, -1.0};
  double vx = 0.0, vv = 0.0;
  for (std::size_t i = 0; i < n; ++i) vx += v[i] * x[i], vv += v[i] * v[i];
  State out{};
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i] - 2.0 * vx / vv * v[i];
  return out;
}

constexpr State z0{1.0, 0.0, 0.3, -0.7, 0.8};
// z4' = -z4/2 + cos(3t): particular solution a cos 3t + b sin 3t with a = 2/37, b = 12/37.
constexpr double forced_a = 2.0 / 37.0, forced_b = 12.0 / 37.0;

State modal_rate(double t, const State& z) {
  return {z[1], -z[0], 2.0 * z[3], -2.0 * z[2], -0.5 * z[4] + std::cos(3.0 * t)};
}

State exact(double t) {
  State z{z0[0] * std::cos(t) + z0[1] * std::sin(t), -z0[0] * std::sin(t) + z0[1] * std::cos(t),
          z0[2] * std::cos(2 * t) + z0[3] * std::sin(2 * t), -z0[2] * std::sin(2 * t) + z0[3] * std::cos(2 * t),
          std::exp(-0.5 * t) * (z0[4] - forced_a) + forced_a * std::cos(3 * t) + forced_b * std::sin(3 * t)};
  return reflect(z);
}

OdeSystem oscillators() {
  OdeSystem s;
  s.size = n;
  s.rhs = [](double t, std::span<const double> y, std::span<double> ydot) {
    const State rate = reflect(modal_rate(t, reflect(y)));
    std::copy(rate.begin(), rate.end(), ydot.begin());
    return 0;
  };
  return s;
}

double max_error(const State& y, double t) {
  const State e = exact(t);
  double err = 0.0;
  for (std::size_t i = 0; i < n; ++i) err = std::max(err, std::abs(y[i] - e[i]));
  return err;
}

constexpr double t_end = 2.0;

double fixed_step_error(const std::string& table, const std::string& stepper, int steps) {
  ArkodeOptions o;
  o.table = table;
  o.stepper = stepper;
  o.fixed_dt = t_end / steps;
  const State y0 = exact(0.0);
  ArkodeIntegrator integrator(oscillators(), y0, 0.0, o);
  State y{};
  const auto r = integrator.evolve_to(t_end, y);
  REQUIRE(r.ok());
  // The last step may be shortened by rounding only, so the step count is exact.
  CHECK(integrator.stats().steps == steps);
  return max_error(y, t_end);
}

// Coarsest step count of the ladder steps, 2 steps, 4 steps: the finest error stays well above
// round-off (~1e-13 here) and the coarsest is in the asymptotic range (measured, see report).
int coarsest_steps(int order) {
  switch (order) {
    case 1:
    case 2: return 40;
    case 3: return 24;
    case 4: return 16;
    case 5: return 12;
    case 6: return 8;
    default: return 4;
  }
}

}  // namespace

TEST_CASE("every ARKODE table reaches its nominal order with fixed steps", "[arkode]") {
  const std::vector<std::string> both_steppers{"HEUN_EULER_2_1_2", "ARK324L2SA_ERK_4_2_3", "ZONNEVELD_5_3_4",
                                               "DORMAND_PRINCE_7_4_5", "VERNER_8_5_6", "FEHLBERG_13_7_8",
                                               "SSP_RK2", "SSP_RK3", "RK4"};
  for (const auto& table : lpm::arkode_tables()) {
    for (const std::string stepper : {"erk", "ark_explicit"}) {
      if (stepper == "ark_explicit" &&
          std::find(both_steppers.begin(), both_steppers.end(), table.name) == both_steppers.end())
        continue;
      const int steps = coarsest_steps(table.order);
      const double e1 = fixed_step_error(table.name, stepper, steps);
      const double e2 = fixed_step_error(table.name, stepper, 2 * steps);
      const double e4 = fixed_step_error(table.name, stepper, 4 * steps);
      const double order = std::log2(e2 / e4);
      INFO(table.name << " " << stepper << " errors " << e1 << " " << e2 << " " << e4 << " orders "
                      << std::log2(e1 / e2) << " " << order);
      CHECK(std::abs(order - table.order) <= 0.3);
      CHECK(e4 > 1e-12);  // the finest step is not spoilt by round-off
    }
  }
}

TEST_CASE("adaptive error falls with rtol and stays within a few rtol", "[arkode]") {
  // Measured: max error / rtol over rtol = 1e-4..1e-8 is 0.01-2.3 for these tables, steppers and
  // controllers (largest: BOGACKI_SHAMPINE_4_2_3 with "i"); 5 leaves margin. Every tenfold
  // tightening must lower the error and raise the step count.
  for (const std::string table : {"DORMAND_PRINCE_7_4_5", "ZONNEVELD_5_3_4", "BOGACKI_SHAMPINE_4_2_3", "SSP_RK3",
                                  "VERNER_8_5_6"})
    for (const std::string stepper : {"erk", "ark_explicit"})
      for (const auto& controller : lpm::arkode_controller_names()) {
        double previous_error = 1.0;
        long previous_steps = 0;
        for (const double rtol : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
          ArkodeOptions o;
          o.table = table;
          o.stepper = stepper;
          o.controller = controller;
          o.rtol = rtol;
          o.atol = 1e-2 * rtol;
          const State y0 = exact(0.0);
          ArkodeIntegrator integrator(oscillators(), y0, 0.0, o);
          State y{};
          REQUIRE(integrator.evolve_to(t_end, y).ok());
          const double error = max_error(y, t_end);
          INFO(table << " " << stepper << " " << controller << " rtol " << rtol << " error " << error);
          CHECK(error <= 5.0 * rtol);
          CHECK(error < previous_error);
          CHECK(integrator.stats().steps > previous_steps);
          previous_error = error;
          previous_steps = integrator.stats().steps;
        }
      }
}

TEST_CASE("output times are hit exactly in every step mode", "[arkode]") {
  OdeSystem system = oscillators();
  system.stable_dt = [](double, std::span<const double>) { return 0.03; };
  ArkodeOptions adaptive;
  adaptive.table = "DORMAND_PRINCE_7_4_5";
  adaptive.rtol = 1e-8;
  adaptive.atol = 1e-10;
  ArkodeOptions fixed = adaptive;
  fixed.fixed_dt = 0.07;  // divides no output interval
  ArkodeOptions cfl = adaptive;
  cfl.cfl_fixed = true;
  for (const auto& [options, tolerance] : {std::pair{adaptive, 1e-7}, std::pair{fixed, 1e-7}, std::pair{cfl, 1e-8}})
    for (const std::string stepper : {"erk", "ark_explicit"}) {
      ArkodeOptions o = options;
      o.stepper = stepper;
      const State y0 = exact(0.0);
      ArkodeIntegrator integrator(system, y0, 0.0, o);
      State y{};
      for (int k = 1; k <= 20; ++k) {
        const double tout = 0.1 * k;  // not representable: landing must not rely on step sums
        const auto r = integrator.evolve_to(tout, y);
        REQUIRE(r.ok());
        CHECK(r.t == tout);
        CHECK(integrator.time() == tout);
        const auto& last = integrator.stats().history.back();
        CHECK(last.t + last.dt == Approx(tout).epsilon(1e-14));
        CHECK(max_error(y, tout) < tolerance);  // fixed dt 0.07 with DP5: ~1e-9 measured
      }
      // Consecutive accepted steps chain without gaps.
      const auto& h = integrator.stats().history;
      for (std::size_t i = 1; i < h.size(); ++i) CHECK(h[i].t == Approx(h[i - 1].t + h[i - 1].dt).epsilon(1e-14));
      // Re-asking the current time changes nothing.
      REQUIRE(integrator.evolve_to(2.0, y).ok());
      CHECK(integrator.stats().history.size() == h.size());
    }
}

TEST_CASE("the stability bound caps every adaptive step, the first one included", "[arkode]") {
  // A loose rtol would allow steps of ~0.3; the bound varies in time and is far smaller.
  auto bound = [](double t) { return 0.02 * (1.0 + 0.5 * std::sin(3.0 * t)); };
  OdeSystem system = oscillators();
  system.stable_dt = [&](double t, std::span<const double>) { return bound(t); };
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    ArkodeOptions o;
    o.stepper = stepper;
    o.table = "DORMAND_PRINCE_7_4_5";
    o.rtol = 1e-3;
    o.initial_dt = 0.5;  // too large: must still be capped
    const State y0 = exact(0.0);
    ArkodeIntegrator integrator(system, y0, 0.0, o);
    State y{};
    REQUIRE(integrator.evolve_to(t_end, y).ok());
    const auto& stats = integrator.stats();
    for (const auto& step : stats.history) CHECK(step.dt <= bound(step.t) * (1 + 1e-12));
    CHECK(stats.stability_limited_steps > stats.steps / 2);
    CHECK(stats.steps == static_cast<long>(stats.history.size()));
    // The per-step flags of the history are ARKODE's count of steps its stability bound limited.
    long flagged = 0;
    for (const auto& step : stats.history) flagged += step.stability_limited;
    CHECK(flagged == stats.stability_limited_steps);

    // cfl_fixed: every step is the bound at its start, except the last one that lands on t_end.
    o.cfl_fixed = true;
    ArkodeIntegrator cfl(system, y0, 0.0, o);
    REQUIRE(cfl.evolve_to(t_end, y).ok());
    const auto& h = cfl.stats().history;
    for (std::size_t i = 0; i + 1 < h.size(); ++i) CHECK(h[i].dt == bound(h[i].t));
    CHECK(h.back().dt <= bound(h.back().t));
    CHECK(cfl.stats().stability_limited_steps >= static_cast<long>(h.size()) - 1);
    long cfl_flagged = 0;
    for (const auto& step : h) cfl_flagged += step.stability_limited;
    CHECK(cfl_flagged == cfl.stats().stability_limited_steps);
    CHECK(max_error(y, t_end) < 1e-9);  // DP5 at dt <= 0.03: ~1e-11
  }
}

TEST_CASE("begin_step runs once per step, before any right-hand side of that step", "[arkode]") {
  struct Event {
    bool begin;
    double t;
  };
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    std::vector<Event> events;
    OdeSystem system = oscillators();
    auto rhs = system.rhs;
    system.begin_step = [&](double t, std::span<const double> y) {
      events.push_back({true, t});
      CHECK(max_error({y[0], y[1], y[2], y[3], y[4]}, t) < 1e-6);  // the accepted state at t
    };
    system.rhs = [&](double t, std::span<const double> y, std::span<double> ydot) {
      events.push_back({false, t});
      return rhs(t, y, ydot);
    };
    ArkodeOptions o;
    o.stepper = stepper;
    o.table = "ARK436L2SA_ERK_6_3_4";  // c_s = 1, not FSAL: the case ERKStep 6.4.1 got wrong
    o.rtol = 1e-7;
    const State y0 = exact(0.0);
    ArkodeIntegrator integrator(system, y0, 0.0, o);
    State y{};
    REQUIRE(integrator.evolve_to(1.0, y).ok());
    REQUIRE(integrator.evolve_to(t_end, y).ok());
    const auto& h = integrator.stats().history;
    std::vector<std::vector<double>> rhs_after_begin;
    for (const auto& e : events) {
      if (e.begin) rhs_after_begin.push_back({});
      else if (!rhs_after_begin.empty()) rhs_after_begin.back().push_back(e.t);
    }
    // One call per step start, plus one for the step after the last.
    REQUIRE(rhs_after_begin.size() == h.size() + 1);
    CHECK(events.front().begin);
    for (std::size_t k = 0; k < h.size(); ++k) {
      const auto& times = rhs_after_begin[k];
      INFO("step " << k << " from t = " << h[k].t);
      // f at the step start is evaluated after begin_step (no stale value is reused) ...
      CHECK(std::count_if(times.begin(), times.end(), [&](double t) { return t == h[k].t; }) >= 1);
      // ... and every later evaluation belongs to this step: within it when it was accepted at
      // once (rejected attempts reach further; step 0 also has ARKODE's initial step probes).
      const double end = k > 0 && h[k].failed_attempts == 0 ? h[k].t + h[k].dt * (1 + 1e-14) : t_end;
      for (const double t : times) CHECK((t >= h[k].t && t <= end));
    }
  }
}

namespace {

// y' = -y, y(0) = 1, with y < 0 an invalid state: f refuses it with a recoverable failure.
OdeSystem positive_decay() {
  OdeSystem s;
  s.size = 1;
  s.rhs = [](double, std::span<const double> y, std::span<double> ydot) {
    if (y[0] < 0.0) return 1;
    ydot[0] = -y[0];
    return 0;
  };
  return s;
}

}  // namespace

TEST_CASE("a recoverable right-hand side failure retries the step smaller", "[arkode]") {
  // SSP_RK3's first stage is y (1 - dt): dt = 1.6 gives an invalid stage, dt / 4 = 0.4 does not.
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    ArkodeOptions fixed;
    fixed.stepper = stepper;
    fixed.fixed_dt = 1.6;
    ArkodeOptions adaptive = fixed;
    adaptive.fixed_dt.reset();
    adaptive.initial_dt = 1.6;
    adaptive.rtol = 1e-4;
    for (const auto& o : {fixed, adaptive}) {
      const std::vector<double> y0{1.0};
      ArkodeIntegrator integrator(positive_decay(), y0, 0.0, o);
      std::vector<double> y(1);
      const auto r = integrator.evolve_to(4.0, y);
      INFO(stepper << " " << (o.fixed_dt ? "fixed" : "adaptive") << ": " << r.message);
      REQUIRE(r.ok());
      // Retried at 0.4 (the adaptive run then also shrinks the step for accuracy); no step with
      // an invalid stage (dt > 1) is ever accepted.
      CHECK(integrator.stats().rhs_recoveries >= 1);
      const auto& h = integrator.stats().history;
      CHECK(h.front().failed_attempts >= 1);
      CHECK(h.front().dt <= 0.4 * (1 + 1e-15));
      for (const auto& step : h) CHECK(step.dt < 1.0);
      // Fixed steps of 1.6 (after the first of 0.4) with SSP-RK3 give 2e-2 relative; adaptive 1e-3.
      CHECK(y[0] == Approx(std::exp(-4.0)).epsilon(o.fixed_dt ? 5e-2 : 2e-3));
    }
  }
}

TEST_CASE("a fixed step that f always refuses stops the integration", "[arkode]") {
  // Every step of 1.6 is refused and retried at 0.4, which never gets past the refused stage
  // time t_n + 1.6: after 10 retries the run stops at the state of the last accepted step.
  ArkodeOptions o;
  o.fixed_dt = 1.6;
  const std::vector<double> y0{1.0};
  ArkodeIntegrator integrator(positive_decay(), y0, 0.0, o);
  std::vector<double> y(1);
  const auto r = integrator.evolve_to(40.0, y);
  CHECK(r.flag_name == "ARK_UNREC_RHSFUNC_ERR");
  CHECK(integrator.stats().rhs_recoveries == 10);
  CHECK(r.t == Approx(4.0));  // 10 accepted steps of 0.4
  CHECK(r.message.find("10 step reductions") != std::string::npos);
  // SSP-RK3 with dt = 0.4 on y' = -y: 1.5% relative error after 10 steps (stability function).
  CHECK(y[0] == Approx(std::exp(-r.t)).epsilon(2e-2));
}

TEST_CASE("an inadmissible accepted state is refused like a failed stage", "[arkode]") {
  // y' = -1 from y = 1 with y < 0 inadmissible: every stage rate is valid, so only check_state
  // sees a step that overshoots y = 0. Steps of 1.2 are retried at 0.3, 0.075, ... and the
  // integration creeps towards t = 1 until it stops after 10 retries; no accepted state is < 0.
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    OdeSystem s;
    s.size = 1;
    s.rhs = [](double, std::span<const double>, std::span<double> ydot) {
      ydot[0] = -1.0;
      return 0;
    };
    long refused = 0;
    s.check_state = [&refused](double, std::span<const double> y) { return y[0] < 0.0 ? static_cast<int>(++refused, 1) : 0; };
    ArkodeOptions o;
    o.stepper = stepper;
    o.fixed_dt = 1.2;
    const std::vector<double> y0{1.0};
    ArkodeIntegrator integrator(std::move(s), y0, 0.0, o);
    std::vector<double> y(1);
    const auto r = integrator.evolve_to(3.0, y);
    INFO(stepper << ": " << r.message);
    CHECK_FALSE(r.ok());
    CHECK(r.message.find("inadmissible state") != std::string::npos);
    CHECK(y[0] >= 0.0);
    CHECK(r.t < 1.0);
    CHECK(y[0] == Approx(1.0 - r.t).margin(1e-12));
    CHECK(refused == integrator.stats().rhs_recoveries + 1);  // the last refusal stops it
    CHECK(refused > 10);
    double t = 0.0;
    for (const auto& step : integrator.stats().history) CHECK((t += step.dt) <= 1.0 + 1e-12);
  }
}

TEST_CASE("failures stop the integration with a diagnostic and the last good state", "[arkode]") {
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    ArkodeOptions o;
    o.stepper = stepper;
    o.table = "DORMAND_PRINCE_7_4_5";
    o.rtol = 1e-9;
    o.atol = 1e-12;
    const State y0 = exact(0.0);
    State y{};
    auto failing_after = [](double t_fail, int status) {
      OdeSystem s = oscillators();
      auto rhs = s.rhs;
      s.rhs = [=](double t, std::span<const double> y, std::span<double> ydot) {
        return t > t_fail ? status : rhs(t, y, ydot);
      };
      return s;
    };

    SECTION("persistent recoverable failure") {
      ArkodeIntegrator integrator(failing_after(0.5, 1), y0, 0.0, o);
      const auto r = integrator.evolve_to(1.0, y);
      CHECK_FALSE(r.ok());
      CHECK(r.flag_name == "ARK_UNREC_RHSFUNC_ERR");
      CHECK(r.message.find("recoverable failure") != std::string::npos);
      CHECK(r.message.find("10 step reductions") != std::string::npos);
      CHECK(r.t <= 0.5);
      CHECK(r.t > 0.45);
      CHECK(integrator.time() == r.t);
      CHECK(max_error(y, r.t) < 1e-8);  // y is the accepted state at r.t, not a failed stage
    }
    SECTION("unrecoverable failure") {
      ArkodeIntegrator integrator(failing_after(0.5, -1), y0, 0.0, o);
      const auto r = integrator.evolve_to(1.0, y);
      CHECK(r.flag_name == "ARK_RHSFUNC_FAIL");
      CHECK(r.message.find("rhs failed (-1)") != std::string::npos);
      CHECK(integrator.stats().rhs_recoveries == 0);
      CHECK(max_error(y, r.t) < 1e-8);
    }
    SECTION("exception in a callback") {
      OdeSystem s = oscillators();
      s.stable_dt = [](double t, std::span<const double>) {
        if (t > 0.3) throw std::runtime_error("no sound speed");
        return 0.05;
      };
      ArkodeIntegrator integrator(s, y0, 0.0, o);
      const auto r = integrator.evolve_to(1.0, y);
      CHECK_FALSE(r.ok());
      CHECK(r.message.find("stable_dt threw") != std::string::npos);
      CHECK(r.message.find("no sound speed") != std::string::npos);
      CHECK(max_error(y, r.t) < 1e-8);
    }
    SECTION("max_steps") {
      o.max_steps = 5;
      o.fixed_dt = 0.01;
      o.record_history = false;
      ArkodeIntegrator integrator(oscillators(), y0, 0.0, o);
      const auto r = integrator.evolve_to(1.0, y);
      CHECK(r.flag_name == "ARK_TOO_MUCH_WORK");
      CHECK(r.t == Approx(0.05));
      CHECK(integrator.stats().steps == 5);
      CHECK(integrator.stats().history.empty());
    }
    SECTION("bad calls") {
      ArkodeIntegrator integrator(oscillators(), y0, 0.0, o);
      REQUIRE(integrator.evolve_to(0.5, y).ok());
      CHECK(integrator.evolve_to(0.25, y).flag_name == "ARK_ILL_INPUT");
      std::vector<double> wrong(3);
      CHECK(integrator.evolve_to(1.0, wrong).flag_name == "ARK_ILL_INPUT");
      CHECK(integrator.evolve_to(1.0, y).ok());  // still usable
    }
  }
}

TEST_CASE("invalid options are refused up front", "[arkode]") {
  const State y0 = exact(0.0);
  auto refused = [&](ArkodeOptions o, OdeSystem s = oscillators()) {
    try {
      ArkodeIntegrator integrator(std::move(s), y0, 0.0, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ArkodeOptions o;
  o.table = "DOPRI";
  CHECK(refused(o).find("unknown table 'DOPRI'") != std::string::npos);
  o.table = "KNOTH_WOLKE_3_3";  // no embedding: fixed steps only
  CHECK(refused(o).find("no embedding") != std::string::npos);
  o.fixed_dt = 0.1;
  CHECK(refused(o).empty());
  o = {};
  o.cfl_fixed = true;
  CHECK(refused(o).find("stable_dt") != std::string::npos);
  o = {};
  o.controller = "pd";
  CHECK(refused(o).find("unknown controller") != std::string::npos);
  o = {};
  o.stepper = "dirk";
  CHECK(refused(o).find("unknown stepper") != std::string::npos);
  OdeSystem wrong = oscillators();
  wrong.size = 4;
  CHECK(refused({}, wrong).find("y0 has 5 values") != std::string::npos);
}

TEST_CASE("table list", "[arkode]") {
  // 15 built-in ERK tables of SUNDIALS 6.4 and 3 custom ones, each with its order and embedding.
  CHECK(lpm::arkode_table_names().size() == 18);
  const auto* kw = lpm::find_arkode_table("KNOTH_WOLKE_3_3");
  REQUIRE(kw);
  CHECK(kw->embedded_order == 0);
  const auto* ssp3 = lpm::find_arkode_table("SSP_RK3");
  REQUIRE(ssp3);
  CHECK((ssp3->order == 3 && ssp3->embedded_order == 2 && ssp3->stages == 3));
  CHECK(lpm::find_arkode_table("ARKODE_DORMAND_PRINCE_7_4_5") == nullptr);
}
