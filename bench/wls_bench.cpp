// WLS operators on ~1e5 particles (perturbed lattice, 30 % of the spacing, periodic box):
//   build - all 2D one-sided operator sets (x+, x-, y+, y-, z+, z-) per particle, order p
//           (p = 2 with second derivatives, as Beam-Warming needs; p = 1 first derivatives only);
//   apply - every row of those operator sets to one field, row by row (apply) or all rows of a
//           particle in one pass over its weights (apply_all).
// Counter "per_particle" is the time per particle of one full pass. Candidates (all points
// within 3.2 spacings, ~32 in 2D, ~137 in 3D) come from the lattice indices, not timed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "wls/Operators.hpp"

using namespace lpm;

namespace {

constexpr double kRadius = 3.2;  // in spacings: holds the p = 2 cone stencils with margin

template <int D>
struct Setup {
  std::vector<Vec<D>> x;
  Box<D> box;
  NeighborList nl;
  std::vector<double> f;
};

template <int D>
Setup<D> make_setup() {
  const int n = D == 2 ? 316 : 46;  // 99856 and 97336 particles
  const double h = 1.0 / n;
  Setup<D> s;
  s.box.hi = Vec<D>::Ones();
  s.box.periodic.fill(true);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const int total = D == 2 ? n * n : n * n * n;
  s.x.resize(total);
  auto index = [&](std::array<int, D> c) {
    int id = 0;
    for (int a = D - 1; a >= 0; --a) id = id * n + ((c[a] % n) + n) % n;
    return id;
  };
  for (int id = 0; id < total; ++id) {
    int rest = id;
    for (int a = 0; a < D; ++a) {
      s.x[id][a] = ((rest % n) + 0.5 + u(rng)) * h;
      rest /= n;
    }
  }
  const int w = static_cast<int>(std::ceil(kRadius + 0.6));
  std::vector<std::pair<double, Index>> found;
  for (int id = 0; id < total; ++id) {
    std::array<int, D> c;
    int rest = id;
    for (int a = 0; a < D; ++a) {
      c[a] = rest % n;
      rest /= n;
    }
    found.clear();
    std::array<int, D> o;
    o.fill(-w);
    while (true) {
      std::array<int, D> q;
      for (int a = 0; a < D; ++a) q[a] = c[a] + o[a];
      const int j = index(q);
      if (j != id) {
        const double r = s.box.displacement(s.x[id], s.x[j]).norm();
        if (r <= kRadius * h) found.push_back({r, j});
      }
      int a = 0;
      while (a < D && ++o[a] > w) o[a++] = -w;
      if (a == D) break;
    }
    std::sort(found.begin(), found.end());
    for (const auto& [r, j] : found) s.nl.indices.push_back(j);
    s.nl.offsets.push_back(static_cast<Index>(s.nl.indices.size()));
  }
  s.f.resize(total);
  for (int id = 0; id < total; ++id) s.f[id] = std::sin(6.0 * s.x[id][0]) * std::cos(4.0 * s.x[id][1]);
  return s;
}

template <int D>
const Setup<D>& setup() {
  static const Setup<D> s = make_setup<D>();
  return s;
}

template <int D>
std::vector<WlsOperators<D>> build_all(const Setup<D>& s, int order) {
  WlsOptions o;
  o.order = order;
  o.second_derivatives = order >= 2;
  return build_operator_sets<D>(s.x, s.nl, s.box, o, one_sided_stencils(D));
}

template <int D>
void BM_build_one_sided(benchmark::State& state) {
  const auto& s = setup<D>();
  const int order = static_cast<int>(state.range(0));
  std::size_t full_order = 0, points = 0;
  for (auto _ : state) {
    const auto ops = build_all<D>(s, order);
    for (const auto& o : ops) {
      full_order += count_orders(o)[static_cast<std::size_t>(order)];
      points += o.neighbors.size();
    }
    benchmark::DoNotOptimize(ops.data());
  }
  const double fits = 2.0 * D * s.x.size() * static_cast<double>(state.iterations());
  state.counters["mean_stencil"] = static_cast<double>(points) / fits;
  state.counters["per_particle"] = benchmark::Counter(static_cast<double>(s.x.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["full_order_fraction"] = static_cast<double>(full_order) / fits;
}

// Each derivative separately (apply(ops, which, f, out)): one pass over the weights per row.
template <int D>
void BM_apply_each_row(benchmark::State& state) {
  const auto& s = setup<D>();
  const auto ops = build_all<D>(s, static_cast<int>(state.range(0)));
  std::vector<double> out(s.x.size());
  for (auto _ : state) {
    for (const auto& o : ops)
      for (int r = 0; r < o.n_rows; ++r) {
        apply(o, derivative_of_row<D>(r), s.f, out);
        benchmark::DoNotOptimize(out.data());
      }
  }
  state.counters["per_particle"] = benchmark::Counter(static_cast<double>(s.x.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// All rows of a set in one pass (apply_all(ops, f, out)).
template <int D>
void BM_apply_all_rows(benchmark::State& state) {
  const auto& s = setup<D>();
  const auto ops = build_all<D>(s, static_cast<int>(state.range(0)));
  std::vector<double> out(s.x.size() * ops.front().n_rows);
  for (auto _ : state) {
    for (const auto& o : ops) {
      apply_all(o, s.f, out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.counters["per_particle"] = benchmark::Counter(static_cast<double>(s.x.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_build_one_sided, 2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_build_one_sided, 3)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_apply_each_row, 2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_apply_each_row, 3)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_apply_all_rows, 2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_apply_all_rows, 3)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
