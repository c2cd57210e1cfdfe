// Polynomials of degree <= p must be differentiated to round-off by every order, dimension,
// stencil kind, weight kind and point set; a fit that silently lost an order would fail here.
#include <catch2/catch.hpp>

#include "WlsTestSupport.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

template <int D>
std::vector<Stencil> all_stencils() {
  std::vector<Stencil> out{{StencilKind::central, 0, 1}};
  for (const auto kind : {StencilKind::one_sided, StencilKind::upwind_biased})
    for (int a = 0; a < D; ++a)
      for (const int side : {1, -1}) out.push_back({kind, a, side});
  return out;
}

// Patch half-width and candidate radius (in spacings) that hold the largest (doubled) order-4
// stencil of each dimension.
template <int D>
constexpr int kPatch = D == 1 ? 8 : D == 2 ? 9 : 7;
template <int D>
constexpr double kRadius = D == 1 ? 6.0 : D == 2 ? 6.5 : 4.8;
template <int D>
constexpr std::size_t kQueries = D == 1 ? 3 : D == 2 ? 7 : 9;

template <int D>
void check_exact(LatticeKind lattice, WeightKind weight) {
  const double h = 0.1;
  Vec<D> x0;
  const double c[3] = {0.31, -0.17, 0.23};
  for (int a = 0; a < D; ++a) x0[a] = c[a];
  const auto x = patch<D>(lattice, kPatch<D>, h, x0);
  const auto nl = brute_force_neighbors<D>(x, kQueries<D>, kRadius<D> * h);
  std::mt19937 rng(7);
  for (int p = 1; p <= 4; ++p) {
    const Polynomial<D> poly(p, rng);
    std::vector<double> f(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) f[j] = poly.eval(x[j]);
    for (const auto& stencil : all_stencils<D>()) {
      WlsOptions o;
      o.order = p;
      o.weight = weight;
      o.stencil = stencil;
      o.second_derivatives = p >= 2;
      const auto ops = build_operators<D>(x, nl, Box<D>{}, o);
      const int n_rows = ops.n_rows;
      // Relative to the largest exact value of the same derivative order over the queries:
      // weights scale like 1/h^k with stencil condition numbers up to ~1e3 for p = 4, so
      // round-off stays near 1e-16 * 1e3 / h^2 ~ 1e-11 of the values, well below 1e-9.
      double scale[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < nl.size(); ++i)
        for (int r = 0; r < n_rows; ++r)
          scale[r < D ? 0 : 1] = std::max(scale[r < D ? 0 : 1], std::abs(poly.eval(x[i], derivative_counts<D>(r))));
      for (std::size_t i = 0; i < nl.size(); ++i) {
        INFO("D=" << D << " p=" << p << " stencil=" << to_string(stencil.kind) << " axis=" << stencil.axis
                  << " side=" << stencil.side << " weight=" << to_string(weight) << " lattice="
                  << static_cast<int>(lattice) << " query=" << i << " stencil size=" << ops.neighbors_of(i).size());
        REQUIRE(ops.order_used[i] == p);
        for (int r = 0; r < n_rows; ++r) {
          const double exact = poly.eval(x[i], derivative_counts<D>(r));
          const double got = apply(ops, derivative_of_row<D>(r), i, f);
          INFO("row " << r);
          REQUIRE(std::abs(got - exact) <= 1e-9 * scale[r < D ? 0 : 1]);
        }
      }
    }
  }
}

}  // namespace

TEST_CASE("WLS derivatives reproduce polynomials of degree <= p to round-off", "[wls]") {
  for (const auto lattice : {LatticeKind::uniform, LatticeKind::hexagonal, LatticeKind::perturbed}) {
    check_exact<1>(lattice, WeightKind::gaussian);
    check_exact<2>(lattice, WeightKind::gaussian);
    check_exact<3>(lattice, WeightKind::gaussian);
  }
  for (const auto weight : {WeightKind::uniform, WeightKind::inverse_distance, WeightKind::wendland}) {
    check_exact<1>(LatticeKind::perturbed, weight);
    check_exact<2>(LatticeKind::perturbed, weight);
    check_exact<3>(LatticeKind::perturbed, weight);
  }
}
