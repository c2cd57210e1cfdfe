// One evaluation of the method-of-lines right-hand side (SemiDiscretisation::rhs: images,
// filtered neighbour lists, WLS operators of every axis and side, upwind rates) on a periodic
// uniform gas with a small smooth perturbation, per dimension, spatial order and limiter.
// Reports particle evaluations per second (items/s). The neighbour list is not rebuilt (the
// state does not move between calls), which is the common case under the skin rule.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "BenchLattice.hpp"
#include "forms/particle/SemiDiscretisation.hpp"

using namespace lpm;
using lpm::bench::lattice;

namespace {

template <int D>
void BM_rhs(benchmark::State& state) {
  const int per_axis = static_cast<int>(state.range(0));
  MolOptions o;
  o.spatial_order = static_cast<int>(state.range(1));
  o.limited = state.range(2) != 0;
  const Particles<D> p = lattice<D>(per_axis);
  Box<D> box;
  box.periodic.fill(true);
  SemiDiscretisation<D> sd(box, BoundaryKinds<D>{}, {Polytropic{1.4}}, p, o);
  std::vector<double> y(sd.state_size()), ydot(sd.state_size());
  sd.pack(p, y);
  for (auto _ : state) {
    if (sd.rhs(0.0, y, ydot) != 0) state.SkipWithError("rhs failed");
    benchmark::DoNotOptimize(ydot.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(p.size()));
  state.counters["particles"] = static_cast<double>(p.size());
}

void args(benchmark::internal::Benchmark* b, int per_axis) {
  for (int order = 1; order <= 4; ++order) b->Args({per_axis, order, 0});
  for (int order = 2; order <= 4; ++order) b->Args({per_axis, order, 1});
  b->ArgNames({"per_axis", "order", "limited"});
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_rhs<1>)->Apply([](auto* b) { args(b, 10000); });
BENCHMARK(BM_rhs<2>)->Apply([](auto* b) { args(b, 100); });
BENCHMARK(BM_rhs<3>)->Apply([](auto* b) { args(b, 20); });

BENCHMARK_MAIN();
