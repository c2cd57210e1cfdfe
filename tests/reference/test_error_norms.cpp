#include <catch2/catch.hpp>
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

#include "reference/ErrorNorms.hpp"

using namespace lpm;

TEST_CASE("Error norms are weighted means over the samples", "[reference][norms]") {
  const std::vector<double> num{1.0, 2.0, 3.0, 4.0};
  const std::vector<double> exact{1.5, 2.0, 2.0, 4.0};
  const std::vector<double> w{1.0, 1.0, 2.0, 4.0};
  const ErrorNorms e = error_norms(std::span<const double>(num), exact, w);
  // |e| = 0.5, 0, 1, 0 with weights 1, 1, 2, 4 (total 8).
  CHECK(e.L1 == Approx(2.5 / 8.0).epsilon(1e-15));
  CHECK(e.L2 == Approx(std::sqrt(2.25 / 8.0)).epsilon(1e-15));
  CHECK(e.Linf == 1.0);
}

TEST_CASE("Volume weights make L1 a quadrature of the integral", "[reference][norms]") {
  // Non-uniform points on [0, 1] with their cell widths as weights (mass * specific volume):
  // the L1 of e(x) = x^2 tends to int_0^1 x^2 dx = 1/3 whatever the spacing.
  std::vector<double> x, w, zero;
  const int n = 4000;
  double left = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const double right = s * s;  // clustered towards 0
    x.push_back(0.5 * (left + right));
    w.push_back(right - left);
    zero.push_back(0.0);
    left = right;
  }
  const ErrorNorms e = error_norms(std::span<const double>(x), std::span<const double>(zero),
                                   [](double xi) { return xi * xi; }, w);
  // Midpoint rule: error ~ sum w^3/12 ~ 1e-7 here.
  CHECK(std::abs(e.L1 - 1.0 / 3.0) <= 1e-6);
  CHECK(std::abs(e.L2 - std::sqrt(1.0 / 5.0)) <= 1e-6);
  CHECK(e.Linf == Approx(x.back() * x.back()));
}

TEST_CASE("Error norms reject inconsistent input and expose NaN", "[reference][norms]") {
  const std::vector<double> a{1.0, 2.0}, b{1.0}, w{1.0, 1.0}, neg{1.0, -1.0};
  CHECK_THROWS_AS(error_norms(std::span<const double>(a), b, w), std::invalid_argument);
  CHECK_THROWS_AS(error_norms(std::span<const double>(a), a, neg), std::invalid_argument);
  const std::vector<double> with_nan{std::nan(""), 2.0};
  const ErrorNorms e = error_norms(std::span<const double>(with_nan), a, w);
  CHECK(std::isnan(e.L1));
  CHECK(std::isnan(e.Linf));
}
