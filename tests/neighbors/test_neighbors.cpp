// Neighbour search against brute force: every method must return exactly the brute-force
// lists (same sets, same order), for uniform, random and strongly clustered points, open and
// periodic axes, separate query sets, points at exactly the radius, and duplicates.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "neighbors/CellList.hpp"
#include "neighbors/KdTree.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "../support/NeighborLists.hpp"

using namespace lpm;
using lpm::test::first_difference;

namespace {

// The contract written out directly: all pairs, exact test, sort by (distance, index).
template <int D>
NeighborList brute_force(const std::vector<Vec<D>>& sources, const std::vector<Vec<D>>& queries,
                         const Box<D>& box, double radius, bool queries_are_sources) {
  NeighborList list;
  std::vector<Neighbor> found;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    found.clear();
    for (std::size_t j = 0; j < sources.size(); ++j) {
      const double d2 = squared_distance(box, queries[i], box.wrap(sources[j]));
      if (d2 <= radius * radius && !(queries_are_sources && i == j)) {
        found.push_back({static_cast<Index>(j), d2});
      }
    }
    std::sort(found.begin(), found.end());
    for (const auto& n : found) list.indices.push_back(n.index);
    list.offsets.push_back(static_cast<Index>(list.indices.size()));
  }
  return list;
}

double mean_neighbours(const NeighborList& list) {
  return list.size() ? static_cast<double>(list.indices.size()) / static_cast<double>(list.size()) : 0.0;
}

template <int D>
Box<D> unit_box(std::array<bool, D> periodic) {
  Box<D> box;
  box.periodic = periodic;
  return box;
}

template <int D>
std::vector<Vec<D>> uniform_points(std::size_t n, const Box<D>& box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<D>> x(n);
  for (auto& p : x) {
    for (int k = 0; k < D; ++k) p[k] = box.lo[k] + u(rng) * (box.hi[k] - box.lo[k]);
  }
  return x;
}

// Gaussian clusters (sigma 0.01) holding 90% of the points over a uniform background: the
// cluster cores are about 1000 times denser than the background in 2D and 3D.
template <int D>
std::vector<Vec<D>> clustered_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<Vec<D>> centres(4);
  for (auto& c : centres) {
    for (int k = 0; k < D; ++k) c[k] = 0.2 + 0.6 * u(rng);
  }
  std::vector<Vec<D>> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 10 == 0) {
      for (int k = 0; k < D; ++k) x[i][k] = u(rng);
    } else {
      const auto& c = centres[i % centres.size()];
      for (int k = 0; k < D; ++k) x[i][k] = c[k] + g(rng);
    }
  }
  return x;
}

template <int D>
void check_all_methods(const std::vector<Vec<D>>& sources, const std::vector<Vec<D>>& queries,
                       const Box<D>& box, double radius, bool queries_are_sources) {
  const auto want = brute_force(sources, queries, box, radius, queries_are_sources);
  for (auto method : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    INFO("method " << search_method_name(method) << ", D = " << D << ", radius " << radius);
    const auto got = find_neighbors<D>(sources, queries, box, radius, method, queries_are_sources);
    CHECK(first_difference(got, want) == "");
  }
}

template <int D>
void check_all_methods(const std::vector<Vec<D>>& points, const Box<D>& box, double radius) {
  check_all_methods(points, points, box, radius, true);
}

// Radius giving about `k` neighbours for n uniform points in the unit box.
double radius_for(int D, std::size_t n, double k) {
  const double ball = D == 1 ? 2.0 : D == 2 ? M_PI : 4.0 * M_PI / 3.0;
  return std::pow(k / (static_cast<double>(n) * ball), 1.0 / D);
}

// Every subset of periodic axes in 1D and 2D; in 3D (to keep the brute force quick) none, one
// (first or last), two, and all.
template <int D>
std::vector<std::array<bool, D>> periodicity_cases() {
  std::vector<std::array<bool, D>> cases;
  for (int mask = 0; mask < (1 << D); ++mask) {
    if (D == 3 && (mask == 2 || mask == 5 || mask == 6)) continue;
    std::array<bool, D> p{};
    for (int k = 0; k < D; ++k) p[k] = (mask >> k) & 1;
    cases.push_back(p);
  }
  return cases;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("lattice: analytic neighbour counts and brute force", "[neighbors]", ((int D), D), 1, 2, 3) {
  // Spacing 1/8 and radius 2/8 are exact in binary, so lattice points at exactly the radius
  // are found: with the minimum image every point has #{m in Z^D : 0 < |m|^2 <= 4} neighbours
  // (4, 12, 32 in 1D, 2D, 3D).
  const int per_axis = 8;
  const double h = 1.0 / per_axis;
  std::vector<Vec<D>> x;
  std::array<int, D> m{};
  while (true) {
    Vec<D> p;
    for (int k = 0; k < D; ++k) p[k] = h * m[k];
    x.push_back(p);
    int k = 0;
    for (; k < D; ++k) {
      if (++m[k] < per_axis) break;
      m[k] = 0;
    }
    if (k == D) break;
  }
  const int expected = D == 1 ? 4 : D == 2 ? 12 : 32;
  for (const auto& periodic : periodicity_cases<D>()) {
    const auto box = unit_box<D>(periodic);
    check_all_methods(x, box, 2 * h);
    if (std::all_of(periodic.begin(), periodic.end(), [](bool p) { return p; })) {
      const auto list = find_neighbors<D>(x, box, 2 * h);
      for (std::size_t i = 0; i < list.size(); ++i) REQUIRE(list.of(i).size() == expected);
    }
  }
}

TEMPLATE_TEST_CASE_SIG("uniform random points, open and periodic axes", "[neighbors]", ((int D), D), 1, 2, 3) {
  const std::size_t n = 1500;
  const double radius = radius_for(D, n, 20.0);
  for (const auto& periodic : periodicity_cases<D>()) {
    const auto box = unit_box<D>(periodic);
    const auto x = uniform_points<D>(n, box, 17 + D);
    CHECK(choose_search_method<D>(x, box, radius) == SearchMethod::CellList);
    check_all_methods(x, box, radius);
    CHECK(mean_neighbours(find_neighbors<D>(x, box, radius)) > 10.0);
  }
}

TEMPLATE_TEST_CASE_SIG("clustered points with 1000x density contrast", "[neighbors]", ((int D), D), 1, 2, 3) {
  const std::size_t n = 1500;
  const auto x = clustered_points<D>(n, 5 + D);
  // About 20 neighbours in the cluster cores in 2D and 3D, almost none in the background.
  const double radius = D == 1 ? 2e-4 : D == 2 ? 0.004 : 0.012;
  for (const auto& periodic : periodicity_cases<D>()) {
    const auto box = unit_box<D>(periodic);
    check_all_methods(x, box, radius);
  }
  if (D > 1) {
    CHECK(choose_search_method<D>(x, unit_box<D>({}), radius) == SearchMethod::KdTree);
  }
}

TEMPLATE_TEST_CASE_SIG("separate query and source sets", "[neighbors]", ((int D), D), 1, 2, 3) {
  const std::size_t n = 1200;
  const double radius = radius_for(D, n, 15.0);
  for (const auto& periodic : periodicity_cases<D>()) {
    const auto box = unit_box<D>(periodic);
    auto sources = uniform_points<D>(n, box, 3);
    // Queries spill out of the box by 0.2 on every side: on open axes they see only the
    // sources near the faces, on periodic axes they are wrapped images.
    Box<D> wider = box;
    wider.lo.array() -= 0.2;
    wider.hi.array() += 0.2;
    const auto queries = uniform_points<D>(700, wider, 4);
    check_all_methods(sources, queries, box, radius, false);

    // Fluid followed by ghosts: the fluid points query the whole set and skip themselves.
    const auto fluid = std::vector<Vec<D>>(sources.begin(), sources.begin() + n / 2);
    check_all_methods(sources, fluid, box, radius, true);
  }
}

TEMPLATE_TEST_CASE_SIG("find_pairs: each pair within the larger of its two radii", "[neighbors]", ((int D), D), 2, 3) {
  // Clustered points (1000x density contrast) with radii that follow the local spacing, as the
  // flux form's support * h does, and a tail of sources that are not queries (the wall mirrors):
  // query i's row must be {j != i : |x_i - x_j| <= max(r_i, r_j)}, sorted by index.
  const std::size_t n = D == 2 ? 1200 : 900, n_queries = n - n / 6;
  const std::vector<Vec<D>> x = clustered_points<D>(n, 17);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  const double base = radius_for(D, n, 12.0);
  for (const auto& periodic : periodicity_cases<D>()) {
    const Box<D> box = unit_box<D>(periodic);
    std::vector<double> radii(n);
    for (std::size_t i = 0; i < n; ++i) radii[i] = std::min(0.45, base * u(rng) * (i % 10 == 0 ? 3.0 : 0.3));
    NeighborList want;
    for (std::size_t i = 0; i < n_queries; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const double r = std::max(radii[i], radii[j]);
        if (j != i && squared_distance(box, x[i], box.wrap(x[j])) <= r * r) want.indices.push_back(static_cast<Index>(j));
      }
      want.offsets.push_back(static_cast<Index>(want.indices.size()));
    }
    NeighborSearch<D> search;
    NeighborList got;
    search.find_pairs(x, n_queries, radii, box, got);
    INFO("D = " << D << ", periodic " << periodic[0] << periodic[1]);
    CHECK(first_difference(got, want) == "");
    CHECK(mean_neighbours(want) > 3.0);
  }
}

TEST_CASE("points at exactly the radius are neighbours, across periodic faces too", "[neighbors]") {
  // All coordinates and distances are exact in binary.
  const std::vector<Vec<2>> x = {Vec<2>(0.0, 0.0), Vec<2>(0.25, 0.0), Vec<2>(0.75, 0.0),
                                 Vec<2>(0.0, 0.5), Vec<2>(0.5, 0.5)};
  for (bool periodic_x : {false, true}) {
    auto box = unit_box<2>({periodic_x, false});
    for (auto method : {SearchMethod::CellList, SearchMethod::KdTree}) {
      INFO(search_method_name(method) << " periodic x " << periodic_x);
      const auto list = find_neighbors<2>(x, box, 0.25, method);
      // 0 sees 1 at 0.25 and, only through the periodic face, 2 at 0.25: ties by index.
      const std::vector<Index> of0(list.of(0).begin(), list.of(0).end());
      CHECK(of0 == (periodic_x ? std::vector<Index>{1, 2} : std::vector<Index>{1}));
      CHECK(list.of(3).empty());
      CHECK(list.of(4).empty());
    }
  }
}

TEST_CASE("duplicates are neighbours at distance zero, ordered by index", "[neighbors]") {
  std::vector<Vec<3>> x = {Vec<3>(0.5, 0.5, 0.5), Vec<3>(0.6, 0.5, 0.5), Vec<3>(0.5, 0.5, 0.5),
                           Vec<3>(0.5, 0.5, 0.5), Vec<3>(0.6, 0.5, 0.5)};
  for (auto method : {SearchMethod::CellList, SearchMethod::KdTree}) {
    INFO(search_method_name(method));
    const auto list = find_neighbors<3>(x, unit_box<3>({true, false, true}), 0.2, method);
    CHECK(std::vector<Index>(list.of(0).begin(), list.of(0).end()) == std::vector<Index>{2, 3, 1, 4});
    CHECK(std::vector<Index>(list.of(2).begin(), list.of(2).end()) == std::vector<Index>{0, 3, 1, 4});
    CHECK(std::vector<Index>(list.of(4).begin(), list.of(4).end()) == std::vector<Index>{1, 0, 2, 3});
  }
  // And in bulk: a random set with every point repeated.
  auto y = uniform_points<3>(600, unit_box<3>({}), 8);
  y.insert(y.end(), y.begin(), y.end());
  check_all_methods(y, unit_box<3>({true, true, false}), radius_for(3, 1200, 20.0));
}

TEST_CASE("points outside the box, unwrapped periodic coordinates and far outliers", "[neighbors]") {
  const auto box = unit_box<2>({true, false});
  auto x = uniform_points<2>(1000, box, 11);
  // Periodic x given unwrapped by whole and fractional box lengths; open y leaving the box.
  for (std::size_t i = 0; i < x.size(); i += 7) x[i][0] += (i % 2 ? 3.0 : -2.0);
  for (std::size_t i = 3; i < x.size(); i += 11) x[i][1] += 0.3;
  // One outlier far away on the open axis: a fine grid would need 1e9 cells, so the cell
  // list coarsens and the automatic choice goes to the kd-tree.
  x.push_back(Vec<2>(0.5, 1e6));
  const double radius = radius_for(2, 1000, 20.0);
  CHECK(choose_search_method<2>(x, box, radius) == SearchMethod::KdTree);
  check_all_methods(x, box, radius);
  CellList<2> cells;
  cells.build(x, box, radius);
  CHECK(static_cast<double>(cells.grid().cell_count()) <= max_cells_per_point * x.size());
}

TEST_CASE("radius just below half a periodic length", "[neighbors]") {
  // Two or three cells per periodic axis, and search spheres reaching both faces.
  for (double radius : {0.49, 0.34}) {
    const auto box = unit_box<3>({true, true, false});
    check_all_methods(uniform_points<3>(300, box, 21), box, radius);
  }
  const auto box1 = unit_box<1>({true});
  check_all_methods(uniform_points<1>(200, box1, 22), box1, 0.4999999);
}

TEST_CASE("reused search objects rebuild cleanly", "[neighbors]") {
  const auto box = unit_box<3>({true, false, false});
  const double radius = radius_for(3, 800, 20.0);
  CellList<3> cells;
  KdTree<3> tree;
  std::vector<Neighbor> found;
  std::vector<std::pair<std::uint32_t, double>> scratch;
  for (std::size_t n : {800, 300, 1000}) {
    const auto x = uniform_points<3>(n, box, n);
    const auto want = brute_force(x, x, box, radius, true);
    cells.build(x, box, radius);
    tree.build(x, box, radius);
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<Index> w(want.of(i).begin(), want.of(i).end());
      cells.query(x[i], static_cast<Index>(i), found);
      std::vector<Index> g;
      for (const auto& f : found) g.push_back(f.index);
      REQUIRE(g == w);
      tree.query(x[i], static_cast<Index>(i), found, scratch);
      g.clear();
      for (const auto& f : found) g.push_back(f.index);
      REQUIRE(g == w);
    }
  }
}

TEST_CASE("a reused NeighborSearch gives fresh results and reports its method", "[neighbors]") {
  NeighborSearch<2> search;
  NeighborList list;
  const auto box = unit_box<2>({false, true});
  const auto uniform = uniform_points<2>(900, box, 31);
  const auto clustered = clustered_points<2>(900, 32);
  // The automatic choice is the cell list for the first and last, the kd-tree for the second.
  const std::vector<std::pair<const std::vector<Vec<2>>*, double>> cases = {
      {&uniform, 0.05}, {&clustered, 0.004}, {&uniform, 0.03}};
  for (const auto& [x, radius] : cases) {
    for (auto method : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
      const auto used = search.find(*x, *x, box, radius, method, true, list);
      CHECK(used == (method == SearchMethod::Automatic ? choose_search_method<2>(*x, box, radius) : method));
      CHECK(first_difference(list, brute_force(*x, *x, box, radius, true)) == "");
    }
  }
  CHECK(choose_search_method<2>(uniform, box, 0.05) == SearchMethod::CellList);
  CHECK(choose_search_method<2>(clustered, box, 0.004) == SearchMethod::KdTree);
}

TEST_CASE("empty point sets", "[neighbors]") {
  const std::vector<Vec<2>> none;
  const auto some = uniform_points<2>(10, unit_box<2>({}), 1);
  for (auto method : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    CHECK(find_neighbors<2>(none, unit_box<2>({true, true}), 0.1, method).size() == 0);
    const auto list = find_neighbors<2>(none, some, unit_box<2>({}), 0.1, method, false);
    REQUIRE(list.size() == 10);
    CHECK(list.indices.empty());
  }
}

TEST_CASE("invalid radii and arguments are rejected", "[neighbors]") {
  const auto x = uniform_points<2>(50, unit_box<2>({}), 2);
  const auto periodic_y = unit_box<2>({false, true});
  for (auto method : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    CHECK_THROWS_AS(find_neighbors<2>(x, periodic_y, 0.5, method), std::invalid_argument);
    CHECK_THROWS_AS(find_neighbors<2>(x, periodic_y, 0.0, method), std::invalid_argument);
    CHECK_THROWS_AS(find_neighbors<2>(x, periodic_y, -0.1, method), std::invalid_argument);
    CHECK_THROWS_AS(find_neighbors<2>(x, periodic_y, std::nan(""), method), std::invalid_argument);
    // Open axes have no such limit.
    CHECK(find_neighbors<2>(x, unit_box<2>({}), 5.0, method).of(0).size() == 49);
  }
  const std::vector<Vec<2>> fewer(x.begin(), x.begin() + 10);
  CHECK_THROWS_AS(find_neighbors<2>(fewer, x, unit_box<2>({}), 0.1, SearchMethod::CellList, true),
                  std::invalid_argument);
}

TEST_CASE("search method names round-trip", "[neighbors]") {
  for (auto m : {SearchMethod::CellList, SearchMethod::KdTree, SearchMethod::Automatic}) {
    CHECK(search_method_from_name(search_method_name(m)) == m);
  }
  CHECK(std::string(search_method_name(SearchMethod::KdTree)) == "kd_tree");
  CHECK_THROWS_AS(search_method_from_name("octree"), std::invalid_argument);
}
