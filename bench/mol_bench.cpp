// One evaluation of the method-of-lines right-hand side (SemiDiscretisation::rhs: images,
// filtered neighbour lists, WLS operators of every axis and side, upwind rates) on a periodic
// uniform gas with a small smooth perturbation, per dimension, spatial order and limiter.
// Reports particle evaluations per second (items/s). The neighbour list is not rebuilt (the
// state does not move between calls), which is the common case under the skin rule.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "mol/SemiDiscretisation.hpp"

using namespace lpm;

namespace {

template <int D>
Particles<D> lattice(int per_axis) {
  Particles<D> p;
  const double h = 1.0 / per_axis;
  long n = 1;
  for (int k = 0; k < D; ++k) n *= per_axis;
  for (long i = 0; i < n; ++i) {
    Vec<D> x;
    long r = i;
    for (int k = 0; k < D; ++k) {
      x[k] = (static_cast<double>(r % per_axis) + 0.5) * h;
      r /= per_axis;
    }
    const double P = 1.0 + 1e-3 * std::sin(2 * std::numbers::pi * x[0]);
    p.push_back(x, Vec<D>::Zero(), 1.0, P, std::pow(h, D), i, 0);
  }
  return p;
}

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
