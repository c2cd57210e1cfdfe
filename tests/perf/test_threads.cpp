// Threaded particle loops give bit-identical results to the serial run: a 2D Sod-like jump
// across x with walls in x and periodic y, Beam-Warming limited (limiter, first-order fallback,
// wall mirrors all active), ten native steps with 1 and with 2 OpenMP threads, then the
// method-of-lines right-hand side (limited, order 2) at the final state; the same steps in the
// 2D flux form. Exact equality is the contract: each particle writes only its own outputs and
// the only reductions are min/max.
#include <catch2/catch.hpp>

#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "forms/particle/SemiDiscretisation.hpp"
#include "time/Arkode.hpp"
#include "time/NativeStepper.hpp"

using namespace lpm;

namespace {

void set_threads(int n) {
#ifdef _OPENMP
  omp_set_num_threads(n);
#else
  (void)n;
#endif
}

Particles<2> jump(int nx, int ny, const Box<2>& box) {
  Particles<2> p;
  const double h = (box.hi[0] - box.lo[0]) / nx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vec<2> x{box.lo[0] + (i + 0.5) * h, box.lo[1] + (j + 0.5) * h};
      const bool left = x[0] < 0.0;
      const double V = left ? 1.0 : 8.0, P = left ? 1.0 : 0.1;
      p.push_back(x, Vec<2>::Zero(), V, P, h * h / V, static_cast<std::int64_t>(p.size()), 0);
    }
  return p;
}

struct Run {
  Particles<2> p;
  StepCounters counters;
  std::vector<double> ydot;
};

struct Tube {
  Box<2> box;
  BoundaryKinds<2> kinds;
  Tube() {
    box.lo = Vec<2>{-0.5, 0.0};
    box.hi = Vec<2>{0.5, 0.1};
    box.periodic = {false, true};
    kinds[0] = {BoundaryKind::Wall, BoundaryKind::Wall};
    kinds[1] = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  }
};

// Ten native steps of the jump with `threads` threads (the particle form unless `conservative`).
Particles<2> native_run(int threads, const NativeOptions& o, StepCounters& counters) {
  set_threads(threads);
  const auto [box, kinds] = Tube();
  NativeStepper<2> stepper(box, kinds, {Polytropic{1.4}}, o);
  Particles<2> p = jump(200, 20, box);
  for (int s = 0; s < 10; ++s) {
    stepper.prepare(p);
    stepper.step(p, stepper.stable_dt(p, 0.5));
  }
  counters = stepper.counters();
  set_threads(1);
  return p;
}

Run run(int threads) {
  const auto [box, kinds] = Tube();
  NativeOptions o;
  o.method = SchemeMethod::BeamWarmingLimited;
  Run r;
  r.p = native_run(threads, o, r.counters);
  set_threads(threads);
  MolOptions mo;
  mo.spatial_order = 2;
  mo.limited = true;
  SemiDiscretisation<2> sd(box, kinds, {Polytropic{1.4}}, r.p, mo);
  std::vector<double> y(sd.state_size());
  r.ydot.resize(sd.state_size());
  sd.pack(r.p, y);
  REQUIRE(sd.rhs(0.0, y, r.ydot) == 0);
  set_threads(1);
  return r;
}

}  // namespace

TEST_CASE("2 threads reproduce the serial native steps and MOL rhs bit for bit", "[threads]") {
  const Run one = run(1), two = run(2);
  REQUIRE(one.p.size() == two.p.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < one.p.size(); ++i) {
    const bool same = one.p.x[i] == two.p.x[i] && one.p.u[i] == two.p.u[i] && one.p.V[i] == two.p.V[i] &&
                      one.p.P[i] == two.p.P[i] && one.p.id[i] == two.p.id[i];
    if (!same) ++differing;
  }
  CHECK(differing == 0);
  CHECK(one.counters.lowered_to_first_order == two.counters.lowered_to_first_order);
  CHECK(one.counters.kept_old_state == two.counters.kept_old_state);
  CHECK(one.counters.order_used == two.counters.order_used);
  CHECK(one.counters.boundary_images == two.counters.boundary_images);
  CHECK(one.ydot == two.ydot);
  // The run must have moved the state, or equality would prove nothing.
  double u_max = 0.0;
  for (const auto& u : one.p.u) u_max = std::max(u_max, u.norm());
  CHECK(u_max > 0.1);
}

TEST_CASE("2 threads reproduce the serial steps of the 2D flux form bit for bit", "[threads]") {
  // Pairs, faces (with the shear term), kernel sums and the pairwise time step all in play.
  NativeOptions o;
  o.method = SchemeMethod::BeamWarmingLimited;
  o.conservative = true;
  o.shear_dissipation = 1.0;
  for (const bool kernel : {false, true}) {
    o.kernel_volumes = kernel;
    StepCounters c1, c2;
    const Particles<2> one = native_run(1, o, c1), two = native_run(2, o, c2);
    REQUIRE(one.size() == two.size());
    std::size_t differing = 0;
    double u_max = 0.0;
    for (std::size_t i = 0; i < one.size(); ++i) {
      if (!(one.x[i] == two.x[i] && one.u[i] == two.u[i] && one.V[i] == two.V[i] && one.P[i] == two.P[i])) ++differing;
      u_max = std::max(u_max, one.u[i].norm());
    }
    CHECK(differing == 0);
    CHECK(c1.lowered_to_first_order == c2.lowered_to_first_order);
    CHECK(c1.kept_old_state == c2.kept_old_state);
    CHECK(u_max > 0.1);
  }
}

namespace {

// The MOL state after ARKODE SSP-RK3 to t = 0.05 with `threads` threads, the N_Vector OpenMP when
// vector_threads > 1; CFL-fixed steps.
std::vector<double> arkode_run(int threads, int vector_threads, long& steps) {
  set_threads(threads);
  const auto [box, kinds] = Tube();
  const Particles<2> p = jump(100, 10, box);
  MolOptions mo;
  mo.spatial_order = 2;
  mo.limited = true;
  SemiDiscretisation<2> sd(box, kinds, {Polytropic{1.4}}, p, mo);
  std::vector<double> y(sd.state_size());
  sd.pack(p, y);
  OdeSystem sys;
  sys.size = y.size();
  sys.rhs = [&sd](double t, std::span<const double> s, std::span<double> r) { return sd.rhs(t, s, r); };
  sys.stable_dt = [&sd](double, std::span<const double> s) { return sd.stable_dt(s, 0.5); };
  sys.begin_step = [&sd](double, std::span<const double> s) { sd.begin_step(s); };
  ArkodeOptions o;
  o.cfl_fixed = true;
  o.vector_threads = vector_threads;
  ArkodeIntegrator integrator(std::move(sys), y, 0.0, o);
  const EvolveResult r = integrator.evolve_to(0.05, y);
  REQUIRE(r.ok());
  steps = integrator.stats().steps;
  set_threads(1);
  return y;
}

}  // namespace

TEST_CASE("ARKODE with the OpenMP N_Vector and 2 threads reproduces serial CFL-fixed steps bit for bit", "[threads][arkode]") {
  if (!arkode_openmp_vector()) {
    WARN("built without the OpenMP N_Vector: nothing to compare");
    return;
  }
  long steps_serial = 0, steps_omp = 0;
  // Fixed steps use only elementwise vector operations (linear sums), threaded or not. Adaptive
  // steps are not compared: the OpenMP error norm sums per thread, and on this jump the last-bit
  // differences change the step sequence (measured: 281 against 291 steps, states 3.6e-5 apart at
  // rtol 1e-5), which is why time.nvector = auto keeps adaptive runs on the serial vector.
  const auto serial = arkode_run(1, 1, steps_serial);
  const auto omp = arkode_run(2, 2, steps_omp);
  CHECK(steps_serial == steps_omp);
  CHECK(steps_serial > 10);
  CHECK(serial == omp);
}
