// One native LP step (neighbours, operators, Strang sweeps, motion) on a periodic uniform gas
// with a small smooth perturbation, per scheme and dimension. Reports particle updates per
// second (items/s) and the split between prepare (neighbours + operators) and the sweeps.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "BenchLattice.hpp"
#include "time/NativeStepper.hpp"

using namespace lpm;
using lpm::bench::lattice;

namespace {

template <int D>
void BM_step(benchmark::State& state) {
  const int per_axis = static_cast<int>(state.range(0));
  const auto method = static_cast<SchemeMethod>(state.range(1));
  Particles<D> p = lattice<D>(per_axis);
  Box<D> box;
  box.lo.setZero();
  box.hi.setOnes();
  box.periodic.fill(true);
  BoundaryKinds<D> kinds;
  for (auto& s : kinds) s = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  NativeOptions opt;
  opt.method = method;
  opt.support = D == 1 ? 3.1 : 2.6;
  NativeStepper<D> stepper(box, kinds, {Polytropic{1.4}}, opt);
  double prepare = 0, sweeps = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    stepper.prepare(p);
    auto t1 = std::chrono::steady_clock::now();
    stepper.step(p, 0.2 * stepper.stable_dt(p, 1.0));
    auto t2 = std::chrono::steady_clock::now();
    prepare += std::chrono::duration<double>(t1 - t0).count();
    sweeps += std::chrono::duration<double>(t2 - t1).count();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(p.size()));
  state.counters["particles"] = static_cast<double>(p.size());
  state.counters["prepare_frac"] = prepare / (prepare + sweeps);
  state.SetLabel(scheme_method_name(method));
}

void args(benchmark::internal::Benchmark* b, int per_axis) {
  for (SchemeMethod m : {SchemeMethod::Upwind, SchemeMethod::BeamWarmingLimited})
    b->Args({per_axis, static_cast<long>(m)});
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_step<1>)->Apply([](auto* b) { args(b, 10000); });
BENCHMARK(BM_step<2>)->Apply([](auto* b) { args(b, 100); });
BENCHMARK(BM_step<3>)->Apply([](auto* b) { args(b, 22); });

BENCHMARK_MAIN();
