// The batched fit (fit_at_order_batch: the normal equations of up to kFitLanes stencils at once,
// vectorised across them) and the refit of built operators on their kept stencils
// (refit_operator_sets, the native stepper's scheme.stencil_reuse).
#include <catch2/catch.hpp>

#include <random>

#include "WlsTestSupport.hpp"
#include "wls/Fit.hpp"
#include "wls/FitCore.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

double largest(std::span<const double> v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Lanes of random stencils (n from M + 1 to kBatchPoints) against the scalar fit of each.
template <int D>
void check_batch_against_scalar(int order, WeightKind weight) {
  std::mt19937 rng(3 + 10 * D + order);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int M = monomial_count(D, order);
  WlsOptions o;
  o.order = order;
  o.weight = weight;
  o.second_derivatives = order >= 2;
  const int n_rows = derivative_row_count(D, o.second_derivatives);
  std::array<int, 9> all_rows{0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::span<const int> rows(all_rows.data(), static_cast<std::size_t>(n_rows));
  WlsWorkspace<D> ws;
  for (int lanes = 1; lanes <= kFitLanes; ++lanes) {
    auto batch = std::make_unique<FitBatch<D>>();
    std::vector<std::vector<Vec<D>>> d(lanes);
    std::vector<std::vector<double>> out(lanes);
    for (int l = 0; l < lanes; ++l) {
      const int n = std::min(kBatchPoints, M + 1 + static_cast<int>((u(rng) + 1.0) * 6.0));
      d[l].resize(n);
      for (int j = 0; j < n; ++j)
        for (int a = 0; a < D; ++a) {
          d[l][j][a] = 0.01 * u(rng);
          batch->d[j][a][l] = d[l][j][a];
        }
      out[l].assign(static_cast<std::size_t>(n_rows) * n, 0.0);
      batch->n[l] = n;
      batch->rows[l] = out[l].data();
    }
    batch->lanes = lanes;
    const unsigned done = fit_at_order_batch<D>(ws.impl().fit, order, *batch, o, rows);
    REQUIRE(done == (1u << lanes) - 1u);
    for (int l = 0; l < lanes; ++l) {
      std::vector<double> ref(out[l].size(), 0.0);
      REQUIRE(fit_derivatives<D>(d[l], o, ws, ref) == order);
      // Both solve the same normal equations, one pivoted and one not: random points in a cube
      // are well spread (cond(B) 10-1e3), so their difference is round-off, ~cond^2 eps.
      const double scale = largest(ref);
      for (std::size_t k = 0; k < ref.size(); ++k) REQUIRE(out[l][k] == Approx(ref[k]).margin(1e-9 * scale));
    }
  }
}

}  // namespace

TEST_CASE("Batched fits agree with the scalar fit in every lane", "[wls]") {
  for (const auto weight : {WeightKind::uniform, WeightKind::gaussian}) {
    check_batch_against_scalar<1>(1, weight);
    check_batch_against_scalar<1>(2, weight);
    check_batch_against_scalar<1>(4, weight);
    check_batch_against_scalar<2>(1, weight);
    check_batch_against_scalar<2>(2, weight);
    check_batch_against_scalar<2>(3, weight);
    check_batch_against_scalar<3>(1, weight);
    check_batch_against_scalar<3>(2, weight);
  }
}

TEST_CASE("A batch leaves degenerate and oversized lanes to the scalar fit, untouched", "[wls]") {
  WlsOptions o;
  o.order = 2;
  o.second_derivatives = true;
  std::array<int, 5> all_rows{0, 1, 2, 3, 4};
  WlsWorkspace<2> ws;
  auto batch = std::make_unique<FitBatch<2>>();
  std::vector<std::vector<double>> out(3);
  // Lane 0: a well-spread 3 x 3 patch; lane 1: collinear points (no quadratic in y can be fitted);
  // lane 2: more points than a batch holds.
  const int n[3] = {8, 8, kBatchPoints + 1};
  for (int l = 0; l < 3; ++l) {
    out[l].assign(5 * static_cast<std::size_t>(n[l]), -7.0);
    batch->n[l] = n[l];
    batch->rows[l] = out[l].data();
  }
  int j = 0;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      if (a != 0 || b != 0) {
        batch->d[j][0][0] = 0.1 * a;
        batch->d[j][1][0] = 0.1 * b;
        batch->d[j][0][1] = 0.1 * (j + 1);
        batch->d[j][1][1] = 0.2 * (j + 1);
        ++j;
      }
  batch->lanes = 3;
  const unsigned done = fit_at_order_batch<2>(ws.impl().fit, 2, *batch, o, all_rows);
  CHECK(done == 1u);
  for (int l = 1; l < 3; ++l)
    for (const double v : out[l]) REQUIRE(v == -7.0);
  // The fitted lane: d/dx of f = x + 3 y^2 at the centre is 1, d2/dy2 is 6 (exact on a quadratic).
  double fx = 0.0, fyy = 0.0;
  j = 0;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      if (a != 0 || b != 0) {
        const double f = 0.1 * a + 3.0 * (0.1 * b) * (0.1 * b);
        fx += out[0][0 * 8 + j] * f;
        fyy += out[0][4 * 8 + j] * f;
        ++j;
      }
  CHECK(fx == Approx(1.0).epsilon(1e-12));
  CHECK(fyy == Approx(6.0).epsilon(1e-12));
}

TEST_CASE("Refitted operators keep their stencils and are exact at the new positions", "[wls]") {
  const Vec<2> x0(0.3, 0.7);
  const double h = 0.05;
  auto x = patch<2>(LatticeKind::perturbed, 6, h, x0, 0.2);
  const std::size_t n_queries = 30;
  const NeighborList nl = brute_force_neighbors<2>(x, n_queries, 2.6 * h);
  const Box<2> box{};
  std::vector<WlsOptions> per_stencil;
  for (const auto& st : one_sided_stencils(2))
    for (int q = 1; q <= 2; ++q) {
      WlsOptions o;
      o.order = q;
      o.second_derivatives = q >= 2;
      o.stencil = st;
      per_stencil.push_back(o);
    }
  std::vector<WlsOperators<2>> sets;
  OperatorBuildScratch<2> scratch;
  build_operator_sets<2>(x, nl, box, std::span<const WlsOptions>(per_stencil), sets, scratch);
  const std::vector<WlsOperators<2>> built = sets;

  SECTION("at the build's positions the weights are the build's to round-off") {
    REQUIRE(refit_operator_sets<2>(x, box, per_stencil, sets, scratch) == 0);
    for (std::size_t s = 0; s < sets.size(); ++s) {
      REQUIRE(sets[s].neighbors == built[s].neighbors);
      REQUIRE(sets[s].order_used == built[s].order_used);
      // Pivoted against unpivoted normal equations on lattice stencils (cond(B) below 1e3).
      const double scale = largest(built[s].weights);
      for (std::size_t k = 0; k < sets[s].weights.size(); ++k)
        REQUIRE(sets[s].weights[k] == Approx(built[s].weights[k]).margin(1e-10 * scale));
    }
  }

  SECTION("moved by up to 0.2 h, the kept stencils differentiate quadratics exactly") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.2 * h, 0.2 * h);
    for (auto& p : x) p += Vec<2>(u(rng), u(rng));
    REQUIRE(refit_operator_sets<2>(x, box, per_stencil, sets, scratch) == 0);
    std::vector<double> f(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) f[k] = 1.0 + 2.0 * x[k][0] - x[k][1] + 3.0 * x[k][0] * x[k][0] + x[k][0] * x[k][1];
    bool moved_weights = false;
    for (std::size_t s = 0; s < sets.size(); ++s) {
      REQUIRE(sets[s].neighbors == built[s].neighbors);
      moved_weights = moved_weights || sets[s].weights != built[s].weights;
      for (std::size_t i = 0; i < n_queries; ++i) {
        if (sets[s].order_used[i] < 2) continue;
        const Vec<2> p = x[i];
        // f_x = 2 + 6 x + y, f_xx = 6, f_y = -1 + x, f_yy = 0, f_xy = 1: round-off of a fit at
        // spacing 0.05 (weights ~1/h^2 = 400 times values ~4) stays below 1e-9.
        CHECK(apply(sets[s], Derivative::x, i, f) == Approx(2.0 + 6.0 * p[0] + p[1]).margin(1e-9));
        CHECK(apply(sets[s], Derivative::y, i, f) == Approx(-1.0 + p[0]).margin(1e-9));
        CHECK(apply(sets[s], Derivative::xx, i, f) == Approx(6.0).margin(1e-8));
        CHECK(apply(sets[s], Derivative::xy, i, f) == Approx(1.0).margin(1e-8));
        CHECK(apply(sets[s], Derivative::yy, i, f) == Approx(0.0).margin(1e-8));
      }
    }
    CHECK(moved_weights);
  }

  SECTION("options other than the build's are refused") {
    std::vector<WlsOptions> other = per_stencil;
    other[1].second_derivatives = false;
    CHECK_THROWS_AS(refit_operator_sets<2>(x, box, other, sets, scratch), std::invalid_argument);
  }
}
