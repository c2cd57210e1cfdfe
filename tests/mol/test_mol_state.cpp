// SemiDiscretisation bookkeeping: state layout, the Verlet skin rule (no neighbour missed, few
// rebuilds), boundary images rebuilt from y, and invalid states reported without throwing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "MolTestSupport.hpp"
#include "neighbors/NeighborSearch.hpp"

using namespace lpm;

namespace {

// A gas on a lattice of nx x ny (D = 2) or nx (D = 1) particles with spacing h, velocity
// field velocity(x) and a smooth pressure bump.
template <int D, class Velocity>
Particles<D> gas(int nx, int ny, double h, Velocity&& velocity) {
  Particles<D> p;
  const int rows = D == 1 ? 1 : ny;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < nx; ++i) {
      Vec<D> x;
      x[0] = (i + 0.5) * h;
      if constexpr (D == 2) x[1] = (j + 0.5) * h;
      const Vec<D> u = velocity(x);
      const double P = 1.0 + 0.1 * std::exp(-50.0 * (x[0] - 0.5) * (x[0] - 0.5));
      p.push_back(x, u, 1.0, P, std::pow(h, D), static_cast<std::int64_t>(p.size()), 0);
    }
  }
  return p;
}

template <int D>
Particles<D> gas_at_rest(int nx, int ny, double h) {
  return gas<D>(nx, ny, h, [](const Vec<D>&) { return Vec<D>::Zero().eval(); });
}

// The filtered lists of the last evaluation equal a fresh search over the same sources.
template <int D>
bool lists_equal_fresh_search(const SemiDiscretisation<D>& sd, const Box<D>& box) {
  const auto sources = sd.sources();
  const std::span<const Vec<D>> fluid = sources.first(sd.particle_count());
  const NeighborList fresh = find_neighbors<D>(sources, fluid, box, sd.radius(), SearchMethod::KdTree, true);
  return fresh.offsets == sd.neighbors().offsets && fresh.indices == sd.neighbors().indices;
}

}  // namespace

TEST_CASE("pack and unpack follow the documented layout", "[mol]") {
  Particles<2> p = gas<2>(6, 4, 0.25, [](const Vec<2>& x) { return Vec<2>(0.3 + x[1], -x[0]); });
  Box<2> box;
  box.hi = Vec<2>(1.5, 1.0);
  box.periodic = {true, true};
  BoundaryKinds<2> kinds{};
  SemiDiscretisation<2> sd(box, kinds, {Polytropic{1.4}}, p, MolOptions{});
  const std::size_t n = p.size();
  REQUIRE(sd.state_size() == n * 6);
  std::vector<double> y(sd.state_size());
  sd.pack(p, y);
  CHECK(y[2 * 3 + 1] == p.x[3][1]);
  CHECK(y[n * 2 + 2 * 5] == p.u[5][0]);
  CHECK(y[n * 4 + 7] == p.V[7]);
  CHECK(y[n * 5 + 9] == p.P[9]);
  Particles<2> q;
  sd.unpack(y, q);
  CHECK(q.x == p.x);
  CHECK(q.u == p.u);
  CHECK(q.m == p.m);
  CHECK(q.id == p.id);
}

TEST_CASE("skin rule: moving particles never miss a neighbour, and lists are rarely rebuilt", "[mol][skin]") {
  // 1D periodic gas drifting at Mach 17 with a Mach 0.85 sinusoidal perturbation, and a
  // sheared 2D gas moving between walls (mirror images rebuilt from y in every evaluation).
  SECTION("1D periodic") {
    const int n = 200;
    const double h = 1.0 / n;
    Particles<1> p = gas<1>(n, 1, h, [](const Vec<1>& x) { return Vec<1>(20.0 + std::sin(2.0 * std::numbers::pi * x[0])); });
    Box<1> box;
    box.periodic = {true};
    SemiDiscretisation<1> sd(box, BoundaryKinds<1>{}, {Polytropic{1.4}}, p, MolOptions{});
    std::vector<double> y(sd.state_size());
    sd.pack(p, y);
    std::int64_t mismatches = 0;
    test::integrate(sd, y, 0.05, 0.2 * h / 22.0, test::Rk::ssp3,
                    [&](const std::vector<double>&) { mismatches += !lists_equal_fresh_search(sd, box); });
    const FormCounters& c = sd.counters();
    INFO("rhs " << c.rhs_calls << ", list builds " << c.list_builds << ", forced in rhs " << c.rebuilds_in_rhs);
    CHECK(mismatches == 0);
    CHECK(c.list_builds > 5);                 // relative motion of many skins: rebuilds did happen
    CHECK(c.list_builds * 10 < c.rhs_calls);  // but far less often than once per rhs
    CHECK(c.rebuilds_in_rhs == 0);            // small steps never exceed the skin within a step
  }
  SECTION("2D with walls") {
    const double h = 0.05;
    Particles<2> p = gas<2>(20, 10, h, [](const Vec<2>& x) {
      return Vec<2>(3.0 + std::sin(4.0 * std::numbers::pi * x[1]), 0.5 * std::sin(2.0 * std::numbers::pi * x[0]) * std::sin(2.0 * std::numbers::pi * x[1]));
    });
    Box<2> box;
    box.hi = Vec<2>(1.0, 0.5);
    box.periodic = {true, false};
    BoundaryKinds<2> kinds{};
    kinds[1] = {BoundaryKind::Wall, BoundaryKind::Wall};
    SemiDiscretisation<2> sd(box, kinds, {Polytropic{1.4}}, p, MolOptions{});
    std::vector<double> y(sd.state_size());
    sd.pack(p, y);
    std::int64_t mismatches = 0;
    test::integrate(sd, y, 0.1, 0.1 * h / 5.5, test::Rk::ssp3,
                    [&](const std::vector<double>&) { mismatches += !lists_equal_fresh_search(sd, box); });
    const FormCounters& c = sd.counters();
    INFO("rhs " << c.rhs_calls << ", list builds " << c.list_builds);
    CHECK(sd.sources().size() > p.size());  // mirrors were present
    CHECK(mismatches == 0);
    CHECK(c.list_builds > 1);
    CHECK(c.list_builds * 10 < c.rhs_calls);
  }
  SECTION("a stage that jumps past the skin forces a rebuild inside rhs") {
    const int n = 100;
    const double h = 1.0 / n;
    Particles<1> p = gas_at_rest<1>(n, 1, h);
    Box<1> box;
    box.periodic = {true};
    SemiDiscretisation<1> sd(box, BoundaryKinds<1>{}, {Polytropic{1.4}}, p, MolOptions{});
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> shift(-2.0 * h, 2.0 * h);  // skin r / 2 = 0.3 * 3.1 h / 2 < h
    for (auto& x : p.x) x[0] += shift(rng);
    std::vector<double> y(sd.state_size()), ydot(sd.state_size());
    sd.pack(p, y);
    REQUIRE(sd.rhs(0.0, y, ydot) == 0);
    CHECK(sd.counters().rebuilds_in_rhs == 1);
    CHECK(lists_equal_fresh_search(sd, box));
  }
}

TEST_CASE("invalid states are counted and returned, never thrown", "[mol]") {
  const int n = 50;
  Particles<1> p = gas_at_rest<1>(n, 1, 1.0 / n);
  Box<1> box;
  box.periodic = {true};
  SemiDiscretisation<1> sd(box, BoundaryKinds<1>{}, {Polytropic{1.4}}, p, MolOptions{});
  std::vector<double> y(sd.state_size()), ydot(sd.state_size(), 1.0);
  sd.pack(p, y);
  REQUIRE(sd.rhs(0.0, y, ydot) == 0);
  REQUIRE(sd.stable_dt(y, 0.5) > 0.0);

  std::vector<double> bad = y;
  bad[3 * n + 3] = -0.5;  // P < 0 (1D layout: x, u, V, P blocks of n)
  bad[3 * n + 8] = 0.0;   // P = floor
  int rc = 0;
  CHECK_NOTHROW(rc = sd.rhs(0.0, bad, ydot));
  CHECK(rc == 2);
  CHECK(ydot[0] == 0.0);
  bad = y;
  bad[2 * n + 5] = -1.0;  // V < 0
  CHECK_NOTHROW(rc = sd.rhs(0.0, bad, ydot));
  CHECK(rc == 1);
  bad = y;
  bad[n + 1] = std::numeric_limits<double>::quiet_NaN();  // a velocity
  bad[7] = std::numeric_limits<double>::infinity();       // a position
  CHECK_NOTHROW(rc = sd.rhs(0.0, bad, ydot));
  CHECK(rc == 2);
  CHECK(sd.stable_dt(bad, 0.5) == 0.0);
  CHECK(sd.counters().invalid_returns == 3);
  CHECK(sd.counters().invalid_particles == 5);
  // A state of the wrong size is an internal error: -1, still no exception.
  CHECK(sd.rhs(0.0, std::span<const double>(y).first(10), ydot) == -1);
  CHECK(sd.last_error().find("values, expected") != std::string::npos);  // the size mismatch, named
  // The good state still evaluates after all that.
  CHECK(sd.rhs(0.0, y, ydot) == 0);
}

TEST_CASE("uniform flow is a steady state of every order, with and without the limiter", "[mol]") {
  // Constant P, V, u: every WLS derivative vanishes (the fits reproduce constants exactly), so
  // the rates must be zero up to round-off (1e-12 of the sound speed per unit length).
  for (int order = 1; order <= 4; ++order) {
    for (bool limited : {false, true}) {
      Particles<2> p = gas_at_rest<2>(12, 12, 1.0 / 12);
      for (auto& P : p.P) P = 1.0;
      for (auto& u : p.u) u = Vec<2>(0.3, -0.2);
      Box<2> box;
      box.periodic = {true, true};
      MolOptions o;
      o.spatial_order = order;
      o.limited = limited;
      SemiDiscretisation<2> sd(box, BoundaryKinds<2>{}, {Polytropic{1.4}}, p, o);
      std::vector<double> y(sd.state_size()), ydot(sd.state_size());
      sd.pack(p, y);
      REQUIRE(sd.rhs(0.0, y, ydot) == 0);
      const std::size_t n = p.size();
      double worst = 0.0;
      for (std::size_t i = 2 * n; i < ydot.size(); ++i) worst = std::max(worst, std::abs(ydot[i]));
      INFO("order " << order << (limited ? " limited" : ""));
      CHECK(worst < 1e-10);
      CHECK(ydot[0] == 0.3);  // x_t = u
      CHECK(ydot[1] == -0.2);
    }
  }
}

TEST_CASE("a gas at rest between walls stays at rest: mirrors are rebuilt consistently", "[mol]") {
  // Mirrors copy P and V and negate the normal velocity (zero here), so every one-sided
  // derivative of the uniform state vanishes at walls as well.
  for (int order = 1; order <= 4; ++order) {
    Particles<2> p = gas_at_rest<2>(12, 12, 1.0 / 12);
    for (auto& P : p.P) P = 1.0;
    Box<2> box;
    box.periodic = {false, true};
    BoundaryKinds<2> kinds{};
    kinds[0] = {BoundaryKind::Wall, BoundaryKind::Wall};
    MolOptions o;
    o.spatial_order = order;
    o.limited = true;
    SemiDiscretisation<2> sd(box, kinds, {Polytropic{1.4}}, p, o);
    std::vector<double> y(sd.state_size()), ydot(sd.state_size(), 1.0);
    sd.pack(p, y);
    REQUIRE(sd.rhs(0.0, y, ydot) == 0);
    CHECK(sd.sources().size() > p.size());
    double worst = 0.0;
    for (double r : ydot) worst = std::max(worst, std::abs(r));
    INFO("order " << order);
    CHECK(worst == 0.0);
  }
}
