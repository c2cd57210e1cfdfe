// Stencil composition rules and the classical 1D formulas the native Beam-Warming scheme uses.
#include <catch2/catch.hpp>
#include <set>

#include "WlsTestSupport.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

// Uniform 1D row x_k = k h, k = -8..8; query 0 is the particle at the origin.
struct Row1D {
  double h = 0.1;
  std::vector<Vec<1>> x;
  NeighborList nl;
  Row1D() {
    x.push_back(Vec<1>(0.0));
    for (int k = 1; k <= 8; ++k) {
      x.push_back(Vec<1>(k * h));
      x.push_back(Vec<1>(-k * h));
    }
    nl = brute_force_neighbors<1>(x, 1, 20 * h);
  }
  // Lattice offset (in spacings) of each stencil point of query 0.
  std::multiset<int> offsets(const WlsOperators<1>& ops) const {
    std::multiset<int> out;
    for (const Index j : ops.neighbors_of(0)) out.insert(static_cast<int>(std::lround(x[j][0] / h)));
    return out;
  }
  double weight_at(const WlsOperators<1>& ops, int row, int k) const {
    const auto nb = ops.neighbors_of(0);
    const auto w = ops.weights_of(0, row);
    for (std::size_t q = 0; q < nb.size(); ++q)
      if (std::lround(x[nb[q]][0] / h) == k) return w[q];
    return 0.0;
  }
};

WlsOptions options_1d(StencilKind kind, int side, int p) {
  WlsOptions o;
  o.order = p;
  o.stencil = {kind, 0, side};
  return o;
}

}  // namespace

TEST_CASE("1D one-sided order 2 on uniform spacing gives the classical three-point formulas", "[wls]") {
  const Row1D row;
  const double h = row.h;
  // Weights act on f_j - f_i, so f' = (3 f_i - 4 f_{i-1} + f_{i-2}) / (2h) means w_{-1} = -2/h,
  // w_{-2} = 1/(2h); f'' = (f_i - 2 f_{i-1} + f_{i-2}) / h^2 means w_{-1} = -2/h^2, w_{-2} = 1/h^2.
  // The fit is a 2 x 2 solve, so only round-off (1e-16 relative, times a condition ~10) separates
  // them; 1e-12 relative is generous.
  for (const auto weight : {WeightKind::uniform, WeightKind::gaussian, WeightKind::inverse_distance}) {
    for (const int side : {-1, 1}) {
      auto o = options_1d(StencilKind::one_sided, side, 2);
      o.weight = weight;
      const auto ops = build_operators<1>(row.x, row.nl, Box<1>{}, o);
      REQUIRE(row.offsets(ops) == std::multiset<int>{side, 2 * side});
      const double s = side;
      CHECK(row.weight_at(ops, 0, side) == Approx(s * 2.0 / h).epsilon(1e-12));
      CHECK(row.weight_at(ops, 0, 2 * side) == Approx(-s * 0.5 / h).epsilon(1e-12));
      CHECK(row.weight_at(ops, 1, side) == Approx(-2.0 / (h * h)).epsilon(1e-12));
      CHECK(row.weight_at(ops, 1, 2 * side) == Approx(1.0 / (h * h)).epsilon(1e-12));
    }
  }
}

TEST_CASE("1D stencils use the documented points", "[wls]") {
  const Row1D row;
  auto stencil_of = [&](StencilKind kind, int side, int p) {
    return row.offsets(build_operators<1>(row.x, row.nl, Box<1>{}, options_1d(kind, side, p)));
  };
  // One-sided order p: exactly the p nearest on that side.
  CHECK(stencil_of(StencilKind::one_sided, -1, 1) == std::multiset<int>{-1});
  CHECK(stencil_of(StencilKind::one_sided, 1, 3) == std::multiset<int>{1, 2, 3});
  CHECK(stencil_of(StencilKind::one_sided, -1, 4) == std::multiset<int>{-1, -2, -3, -4});
  // Upwind-biased: p - 1 upwind and one downwind for p = 3, 4; one-sided below.
  CHECK(stencil_of(StencilKind::upwind_biased, -1, 2) == std::multiset<int>{-1, -2});
  CHECK(stencil_of(StencilKind::upwind_biased, -1, 3) == std::multiset<int>{-1, -2, 1});
  CHECK(stencil_of(StencilKind::upwind_biased, 1, 4) == std::multiset<int>{1, 2, 3, -1});
  // Central: ceil(p/2) on each side.
  CHECK(stencil_of(StencilKind::central, 1, 1) == std::multiset<int>{-1, 1});
  CHECK(stencil_of(StencilKind::central, 1, 2) == std::multiset<int>{-1, 1});
  CHECK(stencil_of(StencilKind::central, 1, 3) == std::multiset<int>{-2, -1, 1, 2});
  CHECK(stencil_of(StencilKind::central, 1, 4) == std::multiset<int>{-2, -1, 1, 2});
}

TEST_CASE("1D upwind-biased order 3 has a third of the one-sided error constant", "[wls]") {
  // The reason the biased stencil exists. For f = x^4 (f' = 0 at the origin) the leading error
  // term is the whole error: (11 f0 - 18 f-1 + 9 f-2 - 2 f-3)/(6h) gives -6 h^3 and
  // (2 f1 + 3 f0 - 6 f-1 + f-2)/(6h) gives 2 h^3.
  const Row1D row;
  std::vector<double> f(row.x.size());
  for (std::size_t j = 0; j < f.size(); ++j) f[j] = std::pow(row.x[j][0], 4);
  const double h3 = row.h * row.h * row.h;
  const auto one = build_operators<1>(row.x, row.nl, Box<1>{}, options_1d(StencilKind::one_sided, -1, 3));
  const auto biased = build_operators<1>(row.x, row.nl, Box<1>{}, options_1d(StencilKind::upwind_biased, -1, 3));
  CHECK(apply(one, Derivative::x, 0, f) == Approx(-6.0 * h3).epsilon(1e-9));
  CHECK(apply(biased, Derivative::x, 0, f) == Approx(2.0 * h3).epsilon(1e-9));
}

TEST_CASE("2D stencils on a square lattice are symmetric across the axis and inside the cone", "[wls]") {
  const auto x = patch<2>(LatticeKind::uniform, 6, 1.0, Vec<2>::Zero());
  const auto nl = brute_force_neighbors<2>(x, 1, 6.0);
  for (int p = 1; p <= 4; ++p) {
    WlsOptions o;
    o.order = p;
    o.stencil = {StencilKind::one_sided, 0, 1};
    const auto ops = build_operators<2>(x, nl, Box<2>{}, o);
    REQUIRE(ops.order_used[0] == p);
    const auto nb = ops.neighbors_of(0);
    CHECK(static_cast<int>(nb.size()) >= stencil_target(2, p, StencilKind::one_sided));
    std::multiset<std::pair<long, long>> pts;
    for (const Index j : nb) pts.insert({std::lround(x[j][0]), std::lround(x[j][1])});
    for (const auto& [a, b] : pts) {
      CHECK(a > 0);
      CHECK(std::abs(b) <= std::tan(60.0 * M_PI / 180.0) * a + 1e-9);
      CHECK(pts.count({a, -b}) == 1);
    }
  }
}

TEST_CASE("Target and minimum stencil sizes follow the documented rule", "[wls]") {
  CHECK(monomial_count(1, 4) == 4);
  CHECK(monomial_count(2, 2) == 5);
  CHECK(monomial_count(3, 4) == 34);
  const int t2[4] = {4, 9, 16, 25}, t3[4] = {6, 16, 34, 60};
  for (int p = 1; p <= 4; ++p) {
    CHECK(stencil_target(2, p, StencilKind::one_sided) == t2[p - 1]);
    CHECK(stencil_target(3, p, StencilKind::central) == t3[p - 1]);
    CHECK(2 * stencil_target(3, p, StencilKind::one_sided) <= max_stencil_size<3>());
    CHECK(stencil_minimum(1, p) == p);
  }
  CHECK(upwind_biased_across(1, 3) == 1);
  CHECK(upwind_biased_across(1, 4) == 1);
  CHECK(upwind_biased_across(2, 2) == 0);
  CHECK(upwind_biased_across(3, 3) == 8);
}
