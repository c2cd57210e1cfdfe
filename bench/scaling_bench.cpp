// Throughput, memory and scaling with particle count (1e4, 1e5, 1e6) of the two integrators on a periodic
// uniform lattice gas with a small smooth perturbation, in 1D, 2D and 3D:
//   BM_native<D>/n/method  one native step (prepare = neighbours + operators, Strang sweeps);
//                          method 0 upwind (first order), 3 beam_warming_limited (second order)
//   BM_mol<D>/n/order      one method-of-lines rhs evaluation (SemiDiscretisation, as ARKODE
//                          calls it; order 2 limited). An ARKODE step with an s-stage explicit
//                          table costs s of these plus vector updates.
//   BM_order<D>/n/order    beam_warming_limited native step with the particles stored in lattice,
//                          shuffled, or shuffled-then-Morton order (particles/Morton.hpp)
// Counters:
//   updates_per_core_s  particles x iterations / (wall time x OpenMP threads)
//   us_per_particle     wall time per particle and iteration: constant when time per step
//                       grows linearly with the particle count
//   peak_bytes_per_particle  (VmHWM at the end - VmRSS before the set-up) / particles, with the
//                       kernel's peak RSS reset (/proc/self/clear_refs = 5) before the set-up:
//                       everything the case allocates (particles, neighbour lists, operators,
//                       scratch), measured by the kernel rather than summed from containers.
// Every case takes one untimed step (or rhs) first, which sizes the reused buffers.
// Sizes are rounded to whole lattices (per_axis^D). Run with OMP_NUM_THREADS=1 for one core.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "BenchLattice.hpp"
#include "forms/particle/SemiDiscretisation.hpp"
#include "particles/Morton.hpp"
#include "time/NativeStepper.hpp"

using namespace lpm;
using lpm::bench::lattice;

namespace {

int threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// A /proc/self/status field in bytes ("VmRSS", "VmHWM").
double status_bytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string k;
  while (in >> k) {
    if (k == key + ":") {
      double kib = 0;
      in >> kib;
      return kib * 1024.0;
    }
    std::getline(in, k);
  }
  return 0.0;
}

// Returns freed heap to the kernel first, so that the next case's allocations raise the RSS.
void reset_peak() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

template <int D>
int per_axis_for(long n) {
  return static_cast<int>(std::lround(std::pow(static_cast<double>(n), 1.0 / D)));
}

template <int D>
Box<D> unit_periodic_box() {
  Box<D> box;
  box.lo.setZero();
  box.hi.setOnes();
  box.periodic.fill(true);
  return box;
}

template <int D>
BoundaryKinds<D> periodic_kinds() {
  BoundaryKinds<D> kinds;
  for (auto& s : kinds) s = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  return kinds;
}

void report(benchmark::State& state, std::size_t n, double wall, double base_rss) {
  const double updates = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(n));
  state.counters["particles"] = static_cast<double>(n);
  state.counters["threads"] = threads();
  state.counters["updates_per_core_s"] = updates / (wall * threads());
  state.counters["us_per_particle"] = 1e6 * wall / updates;
  state.counters["peak_bytes_per_particle"] = (status_bytes("VmHWM") - base_rss) / static_cast<double>(n);
}

// Wall seconds of the benchmark's native steps (prepare + step at 0.2 of the stable dt), after
// one untimed step that sizes every buffer the timed steps reuse.
template <int D>
double timed_native_steps(benchmark::State& state, NativeStepper<D>& stepper, Particles<D>& p) {
  stepper.prepare(p);
  stepper.step(p, 0.2 * stepper.stable_dt(p, 1.0));
  double wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    stepper.prepare(p);
    stepper.step(p, 0.2 * stepper.stable_dt(p, 1.0));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return wall;
}

template <int D>
void BM_native(benchmark::State& state) {
  reset_peak();
  const double base = status_bytes("VmRSS");
  const auto method = static_cast<SchemeMethod>(state.range(1));
  Particles<D> p = lattice<D>(per_axis_for<D>(state.range(0)));
  NativeOptions opt;
  opt.method = method;
  NativeStepper<D> stepper(unit_periodic_box<D>(), periodic_kinds<D>(), {Polytropic{1.4}}, opt);
  report(state, p.size(), timed_native_steps(state, stepper, p), base);
  state.SetLabel(scheme_method_name(method));
}

template <int D>
void BM_mol(benchmark::State& state) {
  reset_peak();
  const double base = status_bytes("VmRSS");
  MolOptions o;
  o.spatial_order = static_cast<int>(state.range(1));
  o.limited = o.spatial_order >= 2;
  const Particles<D> p = lattice<D>(per_axis_for<D>(state.range(0)));
  SemiDiscretisation<D> sd(unit_periodic_box<D>(), periodic_kinds<D>(), {Polytropic{1.4}}, p, o);
  std::vector<double> y(sd.state_size()), ydot(sd.state_size());
  sd.pack(p, y);
  if (sd.rhs(0.0, y, ydot) != 0) state.SkipWithError("rhs failed");
  double wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (sd.rhs(0.0, y, ydot) != 0) state.SkipWithError("rhs failed");
    benchmark::DoNotOptimize(ydot.data());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  report(state, p.size(), wall, base);
  state.SetLabel(o.limited ? "order 2 limited" : "order 1");
}

// Storage order of the same lattice: 0 lattice (row-major) order, 1 shuffled (as after mixing
// or an unordered set-up), 2 shuffled then sorted along the Morton curve (particles/Morton.hpp).
template <int D>
void BM_order(benchmark::State& state) {
  Particles<D> p = lattice<D>(per_axis_for<D>(state.range(0)));
  const Box<D> box = unit_periodic_box<D>();
  if (state.range(1) >= 1) {
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
    reorder(p, order);
  }
  if (state.range(1) == 2) reorder_morton(p, box);
  NativeOptions opt;
  opt.method = SchemeMethod::BeamWarmingLimited;
  NativeStepper<D> stepper(box, periodic_kinds<D>(), {Polytropic{1.4}}, opt);
  report(state, p.size(), timed_native_steps(state, stepper, p), status_bytes("VmRSS"));
  state.counters.erase("peak_bytes_per_particle");
  static const char* names[] = {"lattice order", "shuffled", "shuffled + morton"};
  state.SetLabel(names[state.range(1)]);
}

void sizes(benchmark::internal::Benchmark* b, std::initializer_list<long> ns, std::initializer_list<long> variants) {
  for (long v : variants)
    for (long n : ns) b->Args({n, v});
  b->Unit(benchmark::kMillisecond);
  b->UseRealTime();
}

constexpr long kUpwind = static_cast<long>(SchemeMethod::Upwind);
constexpr long kLimited = static_cast<long>(SchemeMethod::BeamWarmingLimited);

}  // namespace

BENCHMARK(BM_native<1>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {kUpwind, kLimited}); });
BENCHMARK(BM_native<2>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {kUpwind, kLimited}); });
BENCHMARK(BM_native<3>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {kUpwind, kLimited}); });
BENCHMARK(BM_mol<1>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {1, 2}); });
BENCHMARK(BM_mol<2>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {1, 2}); });
BENCHMARK(BM_mol<3>)->Apply([](auto* b) { sizes(b, {10000, 100000, 1000000}, {1, 2}); });

BENCHMARK(BM_order<2>)->Apply([](auto* b) { sizes(b, {100000}, {0, 1, 2}); });
BENCHMARK(BM_order<3>)->Apply([](auto* b) { sizes(b, {100000}, {0, 1, 2}); });

BENCHMARK_MAIN();
