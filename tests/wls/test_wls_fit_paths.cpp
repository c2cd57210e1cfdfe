// The two fit paths of Fit.cpp: fixed-size normal equations for well-spread stencils, the
// column-pivoting QR for nearly degenerate ones. The normal equations are checked against an
// independent least-squares solve (Eigen's complete orthogonal decomposition of the weighted
// monomial matrix); the hand-over is checked on stencils made degenerate on purpose.
#include <catch2/catch.hpp>

#include <Eigen/QR>
#include <random>

#include "WlsTestSupport.hpp"
#include "wls/Fit.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

// Monomials of degree 1..p of q (the Operators.hpp row order: x, y, z, then xx, xy, ...).
template <int D>
std::vector<double> monomials_of(const Vec<D>& q, int p) {
  std::vector<std::vector<double>> by_degree{{1.0}};
  std::vector<std::vector<int>> last{{0}};
  std::vector<double> out;
  for (int deg = 1; deg <= p; ++deg) {
    std::vector<double> next;
    std::vector<int> next_last;
    for (std::size_t k = 0; k < by_degree.back().size(); ++k)
      for (int a = deg == 1 ? 0 : last.back()[k]; a < D; ++a) {
        next.push_back(by_degree.back()[k] * q[a]);
        next_last.push_back(a);
      }
    out.insert(out.end(), next.begin(), next.end());
    by_degree.push_back(next);
    last.push_back(next_last);
  }
  return out;
}

// Weight rows of the first derivatives and (p >= 2) the second ones by an independent solve:
// rows = W B pinv(sqrt(W) B)^T-style least squares, with offsets scaled by the farthest point.
template <int D>
std::vector<double> reference_rows(const std::vector<Vec<D>>& d, const WlsOptions& o) {
  const int n = static_cast<int>(d.size());
  double h = 0.0;
  for (const auto& v : d) h = std::max(h, v.norm());
  const int m = monomial_count(D, o.order);
  Eigen::MatrixXd B(n, m);
  Eigen::VectorXd sw(n);
  for (int j = 0; j < n; ++j) {
    const Vec<D> q = d[j] / h;
    const double t = q.norm() / effective_weight_param(o);
    sw(j) = o.weight == WeightKind::gaussian ? std::exp(-0.5 * t * t) : 1.0;
    const auto phi = monomials_of<D>(q, o.order);
    for (int k = 0; k < m; ++k) B(j, k) = sw(j) * phi[k];
  }
  // Coefficients a = pinv(B) diag(sw) (f_j - f_i): row k of pinv(B) diag(sw).
  const Eigen::MatrixXd pinv = B.completeOrthogonalDecomposition().pseudoInverse();
  const int rows = derivative_row_count(D, o.second_derivatives);
  std::vector<double> out(static_cast<std::size_t>(rows) * n, 0.0);
  for (int r = 0; r < rows && r < m; ++r) {
    // Row r of the derivative layout is monomial r; second derivatives carry alpha! / h^2.
    const bool second = r >= D;
    double factor = 1.0 / h;
    if (second) {
      const int rr = r - D;  // xx, xy, ... : a pure square has alpha! = 2
      int k = 0, a_sq = -1;
      for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b, ++k)
          if (k == rr && a == b) a_sq = a;
      factor = (a_sq >= 0 ? 2.0 : 1.0) / (h * h);
    }
    for (int j = 0; j < n; ++j) out[r * n + j] = pinv(r, j) * sw(j) * factor;
  }
  return out;
}

template <int D>
void check_random_stencils(int order, WeightKind weight) {
  std::mt19937 rng(7 + 10 * D + order);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  WlsOptions o;
  o.order = order;
  o.weight = weight;
  o.second_derivatives = order >= 2;
  WlsWorkspace<D> ws;
  const int n = std::min(max_stencil_size<D>(), 2 * monomial_count(D, order) + 3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec<D>> d(n);
    for (auto& v : d)
      for (int a = 0; a < D; ++a) v[a] = 0.01 * u(rng);
    std::vector<double> rows(static_cast<std::size_t>(derivative_row_count(D, o.second_derivatives)) * n);
    REQUIRE(fit_derivatives<D>(d, o, ws, rows) == order);
    const auto ref = reference_rows<D>(d, o);
    // Random points in a cube are well spread (cond(B) of order 10-1e3 up to order 4): the
    // normal equations' round-off, ~cond^2 eps, stays below 1e-8 relative to the rows' size.
    double scale = 0.0;
    for (const double r : ref) scale = std::max(scale, std::abs(r));
    for (std::size_t k = 0; k < rows.size(); ++k) REQUIRE(rows[k] == Approx(ref[k]).margin(1e-8 * scale));
  }
}

}  // namespace

TEST_CASE("Normal-equation fits agree with an orthogonal least-squares solve", "[wls]") {
  for (int p = 1; p <= 4; ++p) {
    check_random_stencils<1>(std::min(p, 3), WeightKind::uniform);
    check_random_stencils<2>(p, WeightKind::uniform);
    check_random_stencils<2>(p, WeightKind::gaussian);
    check_random_stencils<3>(p, WeightKind::gaussian);
  }
}

TEST_CASE("Nearly degenerate stencils are handed to the QR, which keeps its rank decision", "[wls]") {
  // Six points at distance ~0.1 on a line through the query, pushed off it by eps: the linear
  // fit's second QR pivot is ~eps / 0.1 of the first.
  auto build = [](double eps) {
    std::vector<Vec<2>> x{Vec<2>(0.0, 0.0)};
    for (int k = 1; k <= 3; ++k)
      for (const int s : {1, -1}) x.push_back(Vec<2>(0.1 * k * s, eps * (k % 2 ? 1.0 : -1.0) * s));
    WlsOptions o;
    o.order = 1;
    o.second_derivatives = false;
    return build_operators<2>(x, brute_force_neighbors<2>(x, 1, 1.0), Box<2>{}, o);
  };
  const auto spread = build(0.05);  // well spread: normal equations
  CHECK(spread.normal_equation_fits == 1);
  CHECK(spread.qr_fits == 0);
  CHECK(spread.order_used[0] == 1);
  const auto thin = build(1e-6);  // pivot ratio ~1e-5: below 1e-3, above rank_tolerance 1e-7
  CHECK(thin.normal_equation_fits == 0);
  CHECK(thin.qr_fits == 1);
  CHECK(thin.order_used[0] == 1);
  const auto flat = build(1e-10);  // ratio ~1e-9: the QR finds it rank-deficient, as before
  CHECK(flat.qr_fits >= 1);
  CHECK(flat.order_used[0] == 0);
}
