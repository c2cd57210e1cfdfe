// Degenerate point sets: no NaN, the order drops as documented, and the drop is reported.
#include <catch2/catch.hpp>

#include "WlsTestSupport.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

template <int D>
bool all_finite(const WlsOperators<D>& ops) {
  for (const double w : ops.weights)
    if (!std::isfinite(w)) return false;
  return true;
}

}  // namespace

TEST_CASE("Collinear neighbours in 2D give the minimum-norm linear fit at order 0", "[wls]") {
  // Points on the line y = x/2 through the query: nothing is known across the line.
  std::vector<Vec<2>> x{Vec<2>(0.0, 0.0)};
  for (int k = 1; k <= 6; ++k) {
    x.push_back(Vec<2>(0.1 * k, 0.05 * k));
    x.push_back(Vec<2>(-0.1 * k, -0.05 * k));
  }
  const auto nl = brute_force_neighbors<2>(x, 1, 1.0);
  std::vector<double> f(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) f[j] = 3.0 * x[j][0] - 1.0 * x[j][1];
  for (int p = 1; p <= 4; ++p) {
    WlsOptions o;
    o.order = p;
    const auto ops = build_operators<2>(x, nl, Box<2>{}, o);
    REQUIRE(all_finite(ops));
    CHECK(ops.order_used[0] == 0);
    CHECK(count_orders(ops)[0] == 1);
    // Minimum norm: the gradient's projection on the line direction t = (2, 1)/sqrt(5).
    // grad = (3, -1), grad.t = 5/sqrt(5), so the fit returns (2, 1); round-off only.
    CHECK(apply(ops, Derivative::x, 0, f) == Approx(2.0).epsilon(1e-12));
    CHECK(apply(ops, Derivative::y, 0, f) == Approx(1.0).epsilon(1e-12));
    if (p >= 2) CHECK(apply(ops, Derivative::xx, 0, f) == 0.0);
  }
}

TEST_CASE("A particle alone on one side lowers the order or gets an empty row", "[wls]") {
  SECTION("1D: one point on the right gives order 1, none gives order 0") {
    std::vector<Vec<1>> x{Vec<1>(0.0), Vec<1>(-0.1), Vec<1>(-0.2), Vec<1>(-0.3), Vec<1>(0.1)};
    x.push_back(Vec<1>(-0.4));
    const auto nl = brute_force_neighbors<1>(x, 1, 1.0);
    WlsOptions o;
    o.order = 2;
    o.stencil = {StencilKind::one_sided, 0, 1};
    auto ops = build_operators<1>(x, nl, Box<1>{}, o);
    CHECK(ops.order_used[0] == 1);
    std::vector<double> f{1.0, 0.0, 0.0, 0.0, 1.5, 0.0};
    CHECK(apply(ops, Derivative::x, 0, f) == Approx(5.0).epsilon(1e-12));  // (1.5 - 1)/0.1
    CHECK(apply(ops, Derivative::xx, 0, f) == 0.0);

    x.erase(x.begin() + 4);
    const auto nl_left = brute_force_neighbors<1>(x, 1, 1.0);
    ops = build_operators<1>(x, nl_left, Box<1>{}, o);
    CHECK(ops.order_used[0] == 0);
    CHECK(ops.neighbors_of(0).empty());
    CHECK(apply(ops, Derivative::x, 0, f) == 0.0);
  }
  SECTION("2D: a single point in the x+ half-plane") {
    auto x = patch<2>(LatticeKind::perturbed, 5, 0.1, Vec<2>::Zero());
    const Vec<2> q = x[0];
    std::erase_if(x, [&](const Vec<2>& p) { return p[0] > q[0]; });
    x.push_back(q + Vec<2>(0.1, 0.05));
    const auto nl = brute_force_neighbors<2>(x, 1, 1.0);
    for (int p = 1; p <= 4; ++p) {
      WlsOptions o;
      o.order = p;
      o.stencil = {StencilKind::one_sided, 0, 1};
      const auto ops = build_operators<2>(x, nl, Box<2>{}, o);
      REQUIRE(all_finite(ops));
      CHECK(ops.order_used[0] == 0);
      CHECK(ops.neighbors_of(0).size() == 1);
      // The upwind side of the same particle still reaches the full order.
      o.stencil.side = -1;
      CHECK(build_operators<2>(x, nl, Box<2>{}, o).order_used[0] == p);
    }
  }
}

TEST_CASE("Duplicate positions are ignored and counted", "[wls]") {
  auto x = patch<2>(LatticeKind::perturbed, 6, 0.1, Vec<2>(0.2, 0.1));
  x.insert(x.begin() + 1, x[0]);  // particle 1 sits exactly on particle 0
  const auto nl = brute_force_neighbors<2>(x, 2, 0.6);
  std::mt19937 rng(3);
  const Polynomial<2> poly(2, rng);
  std::vector<double> f(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) f[j] = poly.eval(x[j]);
  f[1] += 1.0;  // a duplicate with a different value must not matter
  WlsOptions o;
  o.order = 2;
  const auto ops = build_operators<2>(x, nl, Box<2>{}, o);
  REQUIRE(all_finite(ops));
  CHECK(ops.coincident_ignored == 2);
  CHECK(ops.order_used[0] == 2);
  CHECK(apply(ops, Derivative::xy, 0, f) == Approx(poly.eval(x[0], {1, 1})).epsilon(1e-9));

  SECTION("only duplicates as neighbours: order 0, empty row") {
    const std::vector<Vec<2>> y{Vec<2>(0.5, 0.5), Vec<2>(0.5, 0.5), Vec<2>(0.5, 0.5)};
    const auto nl_dup = brute_force_neighbors<2>(y, 3, 1.0);
    const auto dup = build_operators<2>(y, nl_dup, Box<2>{}, o);
    CHECK(count_orders(dup)[0] == 3);
    CHECK(dup.coincident_ignored == 6);
    CHECK(dup.neighbors.empty());
  }
}

TEST_CASE("Nearly coincident stencils stay finite", "[wls]") {
  // Points spread 1e-9 of the stencil radius across y: below the rank tolerance (1e-7), so the
  // order drops instead of resolving f_y from differences of ~1e-9 (weights ~1e9).
  std::vector<Vec<2>> x{Vec<2>(0.0, 0.0)};
  for (int k = 1; k <= 8; ++k) x.push_back(Vec<2>(0.1 * k * (k % 2 ? 1 : -1), 1e-10 * k));
  const auto nl = brute_force_neighbors<2>(x, 1, 2.0);
  WlsOptions o;
  o.order = 2;
  const auto ops = build_operators<2>(x, nl, Box<2>{}, o);
  REQUIRE(all_finite(ops));
  CHECK(ops.order_used[0] == 0);
  for (const double w : ops.weights) CHECK(std::abs(w) < 1e3);
}
