// The particle semi-discretisation (src/forms/particle) integrated by ARKODE (src/time/Arkode): every
// exposed table reaches its nominal temporal order on a linear sound wave, adaptive runs meet
// their tolerance, and an invalid state is handled (retried smaller or a clean stop).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "app/Run.hpp"
#include "forms/particle/SemiDiscretisation.hpp"
#include "scene/Setup.hpp"
#include "time/Arkode.hpp"

using namespace lpm;

namespace {

// A linear sound wave of 8 particles per wavelength (k h = 0.785) on 32 particles: smooth, and
// short enough that the time error stays above round-off for the order-8 table at CFL 0.8.
ProblemSpec sound_wave(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o{"particles.spacing=0.03125", "fluid.0.initial.amplitude=1e-3", "fluid.0.initial.wavelength=0.25", "scheme.method=upwind",
                             "time.integrator=arkode", "time.end_time=0.5", "output.times=[0.5]"};
  o.insert(o.end(), extra.begin(), extra.end());
  return read_problem(std::string(LPM_PROBLEMS_DIR) + "/sound_wave_1d.toml", o);
}

struct Solved {
  std::vector<double> y;
  EvolveResult result;
  ArkodeStats stats;
};

Solved integrate(const ProblemSpec& spec, ArkodeOptions options, double t_end) {
  Scene<1> scene = build_scene<1>(spec);
  MolOptions mo;
  mo.spatial_order = static_cast<int>(spec.scheme.order);
  SemiDiscretisation<1> sd(scene.box, scene.boundary, scene.materials, scene.particles, mo);
  std::vector<double> y(sd.state_size());
  sd.pack(scene.particles, y);
  OdeSystem sys;
  sys.size = y.size();
  sys.rhs = [&sd](double t, std::span<const double> s, std::span<double> r) { return sd.rhs(t, s, r); };
  sys.stable_dt = [&sd](double, std::span<const double> s) { return sd.stable_dt(s, 1.0); };
  sys.begin_step = [&sd](double, std::span<const double> s) { sd.begin_step(s); };
  ArkodeIntegrator integrator(std::move(sys), y, 0.0, options);
  Solved out;
  out.result = integrator.evolve_to(t_end, y);
  out.y = y;
  out.stats = integrator.stats();
  return out;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

}  // namespace

// For each table, fixed steps dt = c h / 8 ... at ratios 2: the order is taken from the finest
// pair of steps whose errors lie between 1e-13 (20 times the round-off floor of 5e-15 seen at
// the finest steps of the high-order tables) and 1e-5 (1 % of the wave amplitude: the coarse steps of low-order tables are not yet
// asymptotic). The reference is Fehlberg 13-7-8 at a step 8 times below the finest.
TEST_CASE("ARKODE on the particle RHS: every table reaches its nominal order", "[arkode][mol]") {
  const ProblemSpec spec = sound_wave({"scheme.order=2"});
  const double t_end = 0.5;
  const double h = 0.03125, c = std::sqrt(1.4);
  const std::vector<double> dts{0.8 * h / c, 0.4 * h / c, 0.2 * h / c, 0.1 * h / c, 0.05 * h / c};
  ArkodeOptions ref_options;
  ref_options.table = "FEHLBERG_13_7_8";
  ref_options.fixed_dt = dts.back() / 8.0;
  const Solved ref = integrate(spec, ref_options, t_end);
  REQUIRE(ref.result.ok());
  for (const std::string stepper : {"erk", "ark_explicit"}) {
    for (const ArkodeTableInfo& table : arkode_tables()) {
      if (stepper == "ark_explicit" && table.name != "DORMAND_PRINCE_7_4_5" && table.name != "SSP_RK3" &&
          table.name != "ARK436L2SA_ERK_6_3_4")
        continue;  // ARKStep runs the same tables; a representative subset keeps the test short
      std::vector<double> e;
      for (double dt : dts) {
        ArkodeOptions o;
        o.stepper = stepper;
        o.table = table.name;
        o.fixed_dt = dt;
        const Solved s = integrate(spec, o, t_end);
        e.push_back(s.result.ok() ? max_difference(s.y, ref.y) : 1e300);
      }
      double order = -1.0;
      for (std::size_t k = 0; k + 1 < e.size(); ++k)
        if (e[k] < 1e-5 && e[k + 1] > 1e-13) order = std::log2(e[k] / e[k + 1]);
      std::printf("%-13s %-24s nominal %d  measured %5.2f  errors %s\n", stepper.c_str(), table.name.c_str(),
                  table.order, order, fmt::format("{:.2e}", fmt::join(e, " ")).c_str());
      INFO(stepper << " " << table.name << " nominal " << table.order << " measured " << order);
      CHECK(std::abs(order - table.order) <= 0.3);
    }
  }
}

// Adaptive steps: the error against the reference falls with rtol and stays below 10 rtol
// (local error control does not bound the global error by rtol itself; measured 1.4e-3 to
// 2e-2 of rtol here, with error-test failures at most 1 per run).
TEST_CASE("ARKODE on the particle RHS: adaptive runs meet their tolerance", "[arkode][mol]") {
  const ProblemSpec spec = sound_wave({"scheme.order=2"});
  const double t_end = 0.5;
  ArkodeOptions ref_options;
  ref_options.table = "FEHLBERG_13_7_8";
  ref_options.fixed_dt = 1e-4;
  const Solved ref = integrate(spec, ref_options, t_end);
  REQUIRE(ref.result.ok());
  for (const char* table : {"DORMAND_PRINCE_7_4_5", "BOGACKI_SHAMPINE_4_2_3"}) {
    double previous = 1e300;
    for (double rtol : {1e-4, 1e-6, 1e-8}) {
      ArkodeOptions o;
      o.table = table;
      o.rtol = rtol;
      o.atol = 1e-3 * rtol;  // states are O(1); the wave is 1e-3 of them
      const Solved s = integrate(spec, o, t_end);
      REQUIRE(s.result.ok());
      const double e = max_difference(s.y, ref.y);
      std::printf("%-24s rtol %.0e  error %.2e  steps %ld  error-test failures %ld\n", table, rtol, e, s.stats.steps,
                  s.stats.error_test_failures);
      INFO(table << " rtol " << rtol << " error " << e);
      CHECK(e < 10.0 * rtol);
      CHECK(e < previous);
      previous = e;
    }
  }
}

// A step so large that a stage state becomes invalid: the right-hand side returns a positive
// value, and the run either recovers with smaller steps or stops with a diagnostic; it never
// returns garbage or crashes.
TEST_CASE("ARKODE on the particle RHS: invalid stage states are retried or reported", "[arkode][mol]") {
  const ProblemSpec spec = read_problem(std::string(LPM_PROBLEMS_DIR) + "/sod_1d.toml",
                                        {"scheme.method=upwind", "scheme.form=particle", "time.integrator=arkode",
                                         "particles.spacing=0.01", "time.end_time=0.05", "output.times=[0.05]"});
  ArkodeOptions o;
  o.table = "SSP_RK3";
  o.fixed_dt = 0.05;  // about 40 times the CFL step
  const Solved s = integrate(spec, o, 0.05);
  INFO(s.result.flag_name << ": " << s.result.message);
  if (s.result.ok()) {
    CHECK(s.stats.rhs_recoveries > 0);
  } else {
    CHECK(!s.result.message.empty());
  }
  for (double v : s.y) CHECK(std::isfinite(v));
}
