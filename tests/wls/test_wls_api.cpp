// Options, names, the single-point fits, range building and periodic offsets.
#include <catch2/catch.hpp>

#include "WlsTestSupport.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

TEST_CASE("Stencil and weight kinds round-trip through their names", "[wls]") {
  for (const auto k : {StencilKind::central, StencilKind::one_sided, StencilKind::upwind_biased})
    CHECK(stencil_kind_from_string(to_string(k)) == k);
  for (const auto w : {WeightKind::uniform, WeightKind::inverse_distance, WeightKind::gaussian, WeightKind::wendland})
    CHECK(weight_kind_from_string(to_string(w)) == w);
  CHECK_THROWS_AS(stencil_kind_from_string("upwind"), std::invalid_argument);
  CHECK_THROWS_AS(weight_kind_from_string("cubic"), std::invalid_argument);
}

TEST_CASE("Invalid options are rejected", "[wls]") {
  WlsOptions o;
  CHECK_NOTHROW(validate(o, 2));
  o.order = 5;
  CHECK_THROWS_AS(validate(o, 2), std::invalid_argument);
  o = {};
  o.stencil = {StencilKind::one_sided, 2, 1};
  CHECK_THROWS_AS(validate(o, 2), std::invalid_argument);
  o.stencil = {StencilKind::one_sided, 0, 0};
  CHECK_THROWS_AS(validate(o, 2), std::invalid_argument);
  o = {};
  o.weight = WeightKind::wendland;
  o.weight_param = 0.9;
  CHECK_THROWS_AS(validate(o, 2), std::invalid_argument);
  o.weight_param = 0.0;  // default support 1.5
  CHECK_NOTHROW(validate(o, 2));
  o.cone_half_angle_deg = 100.0;
  CHECK_THROWS_AS(validate(o, 2), std::invalid_argument);
}

TEST_CASE("Derivative rows follow x, y, z, then xx, xy, xz, yy, yz, zz", "[wls]") {
  CHECK(row_of<1>(Derivative::xx) == 1);
  CHECK(row_of<1>(Derivative::y) == -1);
  CHECK(row_of<2>(Derivative::xy) == 3);
  CHECK(row_of<2>(Derivative::yy) == 4);
  CHECK(row_of<2>(Derivative::xz) == -1);
  CHECK(row_of<3>(Derivative::xz) == 5);
  CHECK(row_of<3>(Derivative::zz) == 8);
  CHECK(second_derivative(2, 1) == Derivative::yz);
  for (int r = 0; r < derivative_row_count(3, true); ++r) CHECK(row_of<3>(derivative_of_row<3>(r)) == r);
}

TEST_CASE("The single-point fits are exact for polynomials of their order", "[wls]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec<3>> offsets(40);
  for (auto& d : offsets) d = Vec<3>(u(rng), u(rng), u(rng)) * 0.2;
  WlsWorkspace<3> ws;
  for (int p = 1; p <= 3; ++p) {
    const Polynomial<3> poly(p, rng);
    const Vec<3> xc(0.3, -0.1, 0.2);
    WlsOptions o;
    o.order = p;
    // Interpolation to xc from the points xc + d_j.
    std::vector<double> w(offsets.size());
    REQUIRE(fit_value<3>(offsets, o, ws, w) == p);
    double value = 0.0;
    for (std::size_t j = 0; j < offsets.size(); ++j) value += w[j] * poly.eval(xc + offsets[j]);
    CHECK(value == Approx(poly.eval(xc)).epsilon(1e-11));
    // Derivatives at xc.
    std::vector<double> rows(derivative_row_count(3, true) * offsets.size());
    REQUIRE(fit_derivatives<3>(offsets, o, ws, rows) == p);
    for (int r = 0; r < (p >= 2 ? 9 : 3); ++r) {
      double d = 0.0;
      for (std::size_t j = 0; j < offsets.size(); ++j)
        d += rows[r * offsets.size() + j] * (poly.eval(xc + offsets[j]) - poly.eval(xc));
      CHECK(d == Approx(poly.eval(xc, derivative_counts<3>(r))).epsilon(1e-9).margin(1e-9));
    }
  }
  // Too few points for the order: it drops; a single point interpolates as its value.
  WlsOptions o;
  o.order = 2;
  std::vector<double> w(1);
  CHECK(fit_value<3>(std::span<const Vec<3>>(offsets.data(), 1), o, ws, w) == 0);
  CHECK(w[0] == 1.0);
  CHECK(fit_value<3>(std::span<const Vec<3>>(), o, ws, w) == -1);
  std::vector<double> rows(9 * 5);
  CHECK(fit_derivatives<3>(std::span<const Vec<3>>(offsets.data(), 5), o, ws, rows) == 1);
}

TEST_CASE("Operators built over query ranges and appended equal one build", "[wls]") {
  const auto x = patch<2>(LatticeKind::perturbed, 6, 0.1, Vec<2>::Zero());
  const auto nl = brute_force_neighbors<2>(x, 20, 0.5);
  WlsOptions o;
  o.stencil = {StencilKind::upwind_biased, 1, 1};
  o.order = 3;
  const auto whole = build_operators<2>(x, nl, Box<2>{}, o);
  auto parts = build_operators<2>(x, nl, Box<2>{}, o, 0, 7);
  append_rows(parts, build_operators<2>(x, nl, Box<2>{}, o, 7, 20));
  CHECK(parts.offsets == whole.offsets);
  CHECK(parts.neighbors == whole.neighbors);
  CHECK(parts.weights == whole.weights);
  CHECK(parts.order_used == whole.order_used);
  std::vector<double> f(x.size()), out(whole.size());
  for (std::size_t j = 0; j < x.size(); ++j) f[j] = x[j][1] * x[j][1];
  apply(whole, Derivative::y, f, out);
  for (std::size_t i = 0; i < out.size(); ++i) CHECK(out[i] == Approx(2.0 * x[i][1]).margin(1e-10));
  CHECK_THROWS_AS(apply(whole, Derivative::z, f, out), std::invalid_argument);
}

TEST_CASE("Periodic boxes use minimum-image offsets", "[wls]") {
  // A uniform periodic 1D row; query 0 at x = 0 sees its left neighbours through the boundary.
  Box<1> box;
  box.lo = Vec<1>(0.0);
  box.hi = Vec<1>(1.0);
  box.periodic = {true};
  std::vector<Vec<1>> x;
  for (int k = 0; k < 20; ++k) x.push_back(Vec<1>(k * 0.05));
  const auto nl = brute_force_neighbors<1>(x, x.size(), 0.3, box);
  WlsOptions o;
  o.order = 2;
  o.stencil = {StencilKind::one_sided, 0, -1};
  const auto ops = build_operators<1>(x, nl, box, o);
  std::vector<double> f(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) f[j] = std::sin(2 * M_PI * x[j][0]);
  // Error of the 3-point one-sided formula: (h^2/3) f''' = (h^2/3) (2 pi)^3 ~ 0.2 here.
  CHECK(apply(ops, Derivative::x, 0, f) == Approx(2 * M_PI).margin(0.25));
  CHECK(count_orders(ops)[2] == x.size());
}
