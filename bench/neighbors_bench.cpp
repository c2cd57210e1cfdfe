// Build + query time of the whole neighbour search per particle, ~20 neighbours per particle,
// for uniform random points (where cell lists are meant to win) and Gaussian clusters with
// 1000x density contrast (where the automatic rule picks the kd-tree).
// Counter "per_particle" is CPU time per particle of one find_neighbors call; the label is the
// method actually used (what Automatic chose).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "neighbors/NeighborSearch.hpp"

using namespace lpm;

namespace {

enum class Layout { Uniform, Clustered };

template <int D>
std::vector<Vec<D>> make_points(std::size_t n, Layout layout) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<Vec<D>> centres(4);
  for (auto& c : centres) {
    for (int k = 0; k < D; ++k) c[k] = 0.2 + 0.6 * u(rng);
  }
  std::vector<Vec<D>> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool background = layout == Layout::Uniform || i % 10 == 0;
    for (int k = 0; k < D; ++k) x[i][k] = background ? u(rng) : centres[i % 4][k] + g(rng);
  }
  return x;
}

template <int D>
const std::vector<Vec<D>>& cached_points(std::size_t n, Layout layout) {
  static std::map<std::pair<std::size_t, Layout>, std::vector<Vec<D>>> cache;
  auto [it, inserted] = cache.try_emplace({n, layout});
  if (inserted) it->second = make_points<D>(n, layout);
  return it->second;
}

// Radius with ~20 neighbours on average: uniform density, or the cluster cores (90% of the
// points in 4 Gaussians of sigma 0.01, core density n * 0.9/4 / (2 pi sigma^2)^(D/2)).
double radius_for(int D, std::size_t n, Layout layout) {
  const double ball = D == 2 ? M_PI : 4.0 * M_PI / 3.0;
  double density = static_cast<double>(n);
  if (layout == Layout::Clustered) density *= 0.9 / 4.0 / std::pow(2.0 * M_PI * 1e-4, D / 2.0);
  return std::pow(20.0 / (density * ball), 1.0 / D);
}

// reuse = 0: the free function find_neighbors, which allocates everything afresh each call;
// reuse = 1: one NeighborSearch and NeighborList kept across calls, as in a time loop.
template <int D, Layout layout>
void BM_find_neighbors(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto method = static_cast<SearchMethod>(state.range(1));
  const bool reuse = state.range(2) != 0;
  const auto& x = cached_points<D>(n, layout);
  const Box<D> box;  // unit box, open axes
  const double radius = radius_for(D, n, layout);
  NeighborSearch<D> search;
  NeighborList list;
  SearchMethod used = method;
  for (auto _ : state) {
    if (reuse) {
      used = search.find(x, x, box, radius, method, true, list);
    } else {
      list = find_neighbors<D>(x, box, radius, method);
    }
    benchmark::DoNotOptimize(list.indices.data());
  }
  if (used == SearchMethod::Automatic) used = choose_search_method<D>(x, box, radius);
  state.SetLabel(search_method_name(used));
  state.counters["neighbours"] = static_cast<double>(list.indices.size()) / static_cast<double>(n);
  state.counters["per_particle"] = benchmark::Counter(static_cast<double>(n),
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int method : {static_cast<int>(SearchMethod::CellList), static_cast<int>(SearchMethod::KdTree)}) {
    for (long n : {10'000L, 100'000L, 1'000'000L}) {
      for (int reuse : {0, 1}) b->Args({n, method, reuse});
    }
  }
  b->ArgNames({"n", "method", "reuse"})->Unit(benchmark::kMillisecond)->MinTime(0.3);
}

void clustered_sizes(benchmark::internal::Benchmark* b) {
  for (auto m : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    const int method = static_cast<int>(m);
    b->Args({100'000L, method, 1});
  }
  b->ArgNames({"n", "method", "reuse"})->Unit(benchmark::kMillisecond)->MinTime(0.3);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_find_neighbors, 2, Layout::Uniform)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_find_neighbors, 3, Layout::Uniform)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_find_neighbors, 2, Layout::Clustered)->Apply(clustered_sizes);
BENCHMARK_TEMPLATE(BM_find_neighbors, 3, Layout::Clustered)->Apply(clustered_sizes);

BENCHMARK_MAIN();
