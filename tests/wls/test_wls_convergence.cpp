// Orders of accuracy on a smooth non-polynomial field, on randomly perturbed (30 %) points.
// The spacing is halved three times around a fixed point with the same perturbation pattern, so
// the measured orders are those of one irregular geometry; the error is the largest over the
// central queries and over all first (second) derivative components.
#include <catch2/catch.hpp>
#include <cstdio>

#include "WlsTestSupport.hpp"
#include "wls/Operators.hpp"

using namespace lpm;
using namespace lpm::test;

namespace {

template <int D>
constexpr int kPatch = D == 1 ? 8 : D == 2 ? 9 : 7;
template <int D>
constexpr double kRadius = D == 1 ? 6.0 : D == 2 ? 6.5 : 4.8;
template <int D>
constexpr std::size_t kQueries = D == 1 ? 3 : D == 2 ? 5 : 5;

struct Errors {
  double first = 0.0, second = 0.0;
};

template <int D>
Errors errors_at(double h, const WlsOptions& o) {
  Vec<D> x0;
  const double c[3] = {0.21, -0.13, 0.37};
  for (int a = 0; a < D; ++a) x0[a] = c[a];
  const auto x = patch<D>(LatticeKind::perturbed, kPatch<D>, h, x0);
  const auto nl = brute_force_neighbors<D>(x, kQueries<D>, kRadius<D> * h);
  std::vector<double> f(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) f[j] = smooth<D>(x[j]);
  const auto ops = build_operators<D>(x, nl, Box<D>{}, o);
  Errors e;
  for (std::size_t i = 0; i < nl.size(); ++i) {
    REQUIRE(ops.order_used[i] == o.order);
    for (int r = 0; r < ops.n_rows; ++r) {
      const double err = std::abs(apply(ops, derivative_of_row<D>(r), i, f) - smooth<D>(x[i], derivative_counts<D>(r)));
      (r < D ? e.first : e.second) = std::max(r < D ? e.first : e.second, err);
    }
  }
  return e;
}

template <int D>
void check_orders(const Stencil& stencil) {
  for (int p = 1; p <= 4; ++p) {
    WlsOptions o;
    o.order = p;
    o.stencil = stencil;
    o.second_derivatives = p >= 2;
    // Coarsest spacing: the stencil radius (~4 spacings) spans a fraction of the field's
    // wavelength, so the ladder is asymptotic; the finest keeps round-off (~1e-16/h^2) far
    // below the truncation error of p = 4 second derivatives (~h^3).
    const double h0 = 0.04;
    Errors e[4];
    for (int l = 0; l < 4; ++l) e[l] = errors_at<D>(h0 / (1 << l), o);
    double first[3], second[3];
    for (int l = 0; l < 3; ++l) {
      first[l] = std::log2(e[l].first / e[l + 1].first);
      second[l] = p >= 2 ? std::log2(e[l].second / e[l + 1].second) : 0.0;
    }
    std::printf("wls order D=%d %-13s axis=%d side=%+d p=%d | f' err %.2e orders %.2f %.2f %.2f",
                D, std::string(to_string(stencil.kind)).c_str(), stencil.axis, stencil.side, p, e[3].first,
                first[0], first[1], first[2]);
    if (p >= 2) std::printf(" | f'' err %.2e orders %.2f %.2f %.2f", e[3].second, second[0], second[1], second[2]);
    std::printf("\n");
    INFO("D=" << D << " p=" << p << " stencil=" << to_string(stencil.kind) << " axis=" << stencil.axis
              << " side=" << stencil.side);
    for (int l = 0; l < 3; ++l) {
      CHECK(first[l] >= p - 0.2);
      if (p >= 2) CHECK(second[l] >= p - 1.2);
    }
  }
}

template <int D>
void check_all_stencils() {
  check_orders<D>({StencilKind::central, 0, 1});
  for (const auto kind : {StencilKind::one_sided, StencilKind::upwind_biased})
    for (int a = 0; a < D; ++a)
      for (const int side : {1, -1}) check_orders<D>({kind, a, side});
}

}  // namespace

TEST_CASE("WLS derivative errors converge at the prescribed order in 1D", "[wls]") { check_all_stencils<1>(); }
TEST_CASE("WLS derivative errors converge at the prescribed order in 2D", "[wls]") { check_all_stencils<2>(); }
TEST_CASE("WLS derivative errors converge at the prescribed order in 3D", "[wls]") { check_all_stencils<3>(); }
