#include "wls/Fit.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "wls/FitCore.hpp"

namespace lpm {

namespace {

// Monomials of degree 0..4, ordered by degree; within degree 1 and 2 the order is x, y, z and
// xx, xy, xz, yy, yz, zz, so the first derivative rows come straight out of the fit.
template <int D>
struct MonomialTable {
  static constexpr int kMax = monomial_count(D, 4) + 1;
  std::array<std::array<int, D>, kMax> exponent{};
  std::array<int, kMax> degree{};
  std::array<double, kMax> factorial{};  // prod_k alpha_k!
  std::array<int, 6> end_of_degree{};     // monomials of degree <= p are [0, end_of_degree[p])

  MonomialTable() {
    int n = 0;
    std::array<int, 4> axes{};
    // Multisets of axes a_1 <= ... <= a_deg enumerate each monomial once, in the order above.
    auto emit = [&](auto&& self, int deg, int pos, int lo) -> void {
      if (pos == deg) {
        std::array<int, D> e{};
        for (int k = 0; k < deg; ++k) ++e[axes[k]];
        exponent[n] = e;
        degree[n] = deg;
        double f = 1.0;
        for (int a = 0; a < D; ++a)
          for (int m = 2; m <= e[a]; ++m) f *= m;
        factorial[n] = f;
        ++n;
        return;
      }
      for (int a = lo; a < D; ++a) {
        axes[pos] = a;
        self(self, deg, pos + 1, a);
      }
    };
    for (int deg = 0; deg <= 4; ++deg) {
      emit(emit, deg, 0, 0);
      end_of_degree[deg] = n;
    }
  }
};

template <int D>
const MonomialTable<D>& monomials() {
  static const MonomialTable<D> table;
  return table;
}

double kernel(WeightKind kind, double param, double q) {
  switch (kind) {
    case WeightKind::uniform: return 1.0;
    case WeightKind::inverse_distance: return std::pow(q, -param);
    case WeightKind::gaussian: return std::exp(-(q / param) * (q / param));
    case WeightKind::wendland: {
      const double t = q / param;
      const double s = 1.0 - t;
      return s * s * s * s * (4.0 * t + 1.0);
    }
  }
  return 1.0;
}

// Fills the weighted matrix of monomials [m_begin, m_end) of the offsets divided by h and
// factorises it. Columns are deliberately not equilibrated: with offsets in the unit ball the
// monomials are O(1) on a well-spread stencil, and a point set that is thin in some direction
// then shows up as a small pivot instead of being rescaled into huge weights. Returns h (the stencil radius) or 0 when all offsets vanish.
template <int D>
double factorise(FitScratch<D>& s, std::span<const Vec<D>> offsets, int m_begin, int m_end, const WlsOptions& options) {
  const auto& mono = monomials<D>();
  const int n = static_cast<int>(offsets.size());
  const int m = m_end - m_begin;
  double h = 0.0;
  for (const auto& d : offsets) h = std::max(h, d.norm());
  if (!(h > 0.0)) return 0.0;
  const double param = effective_weight_param(options);
  s.B.resize(n, m);
  s.sqrt_w.resize(n);
  for (int j = 0; j < n; ++j) {
    const Vec<D> q = offsets[j] / h;
    s.sqrt_w(j) = std::sqrt(kernel(options.weight, param, q.norm()));
    std::array<std::array<double, 5>, D> power;
    for (int a = 0; a < D; ++a) {
      power[a][0] = 1.0;
      for (int e = 1; e <= 4; ++e) power[a][e] = power[a][e - 1] * q[a];
    }
    for (int k = 0; k < m; ++k) {
      double phi = s.sqrt_w(j);
      for (int a = 0; a < D; ++a) phi *= power[a][mono.exponent[m_begin + k][a]];
      s.B(j, k) = phi;
    }
  }
  s.qr.setThreshold(options.rank_tolerance);
  s.qr.compute(s.B);
  return h;
}

// Writes one solution row, given y = [v; 0] set by the caller: y <- Q y, then coefficient
// a_k = sum_j y_j sqrt(w_j) (f_j - f_i) and derivative = factor a_k (factor = alpha! / h^|alpha|).
template <int D>
void write_row(FitScratch<D>& s, int n, double factor, double* row) {
  s.y.applyOnTheLeft(s.qr.householderQ());
  for (int j = 0; j < n; ++j) row[j] = s.y(j) * s.sqrt_w(j) * factor;
}

template <int D>
int column_position(const FitScratch<D>& s, int k) {
  const auto& idx = s.qr.colsPermutation().indices();
  for (int p = 0; p < idx.size(); ++p)
    if (idx(p) == k) return p;
  return -1;
}

// The QR path (the nearly degenerate fits that the normal equations hand over):
// column-pivoting Householder QR of the weighted monomial matrix.
// pinv(B)^T e_k = Q [R^-T P^T e_k; 0] (B P = Q R, full rank), all columns at once so that Q is
// applied in one pass over its reflectors.
template <int D>
bool fit_at_order_qr(FitScratch<D>& s, std::span<const Vec<D>> offsets, int order, int first_degree,
                     const WlsOptions& options, std::span<const int> solution_rows, double* rows) {
  const auto& mono = monomials<D>();
  const int m_begin = first_degree == 0 ? 0 : mono.end_of_degree[0];
  const int m_end = mono.end_of_degree[order];
  const int m = m_end - m_begin;
  const int n = static_cast<int>(offsets.size());
  if (n < m) return false;
  const double h = factorise(s, offsets, m_begin, m_end, options);
  if (h == 0.0 || s.qr.rank() < m) return false;
  const auto R = s.qr.matrixQR().topLeftCorner(m, m).template triangularView<Eigen::Upper>();
  const int n_out = static_cast<int>(solution_rows.size());
  s.Y.setZero(n, n_out);
  for (int r = 0; r < n_out; ++r) {
    if (solution_rows[r] >= m) continue;
    s.Y(column_position(s, solution_rows[r]), r) = 1.0;
    R.transpose().solveInPlace(s.Y.col(r).head(m));
  }
  s.Y.applyOnTheLeft(s.qr.householderQ());
  for (int r = 0; r < n_out; ++r) {
    if (solution_rows[r] >= m) continue;
    const int g = m_begin + solution_rows[r];
    const double factor = mono.factorial[g] / std::pow(h, mono.degree[g]);
    double* row = rows + static_cast<std::size_t>(r) * n;
    for (int j = 0; j < n; ++j) row[j] = s.Y(j, r) * s.sqrt_w(j) * factor;
  }
  return true;
}

// Monomials of degree 1..4 as products: monomial k = monomial parent[k] times q[axis[k]]
// (parent 0 is the constant), which reproduces MonomialTable's order (multisets of axes in
// lexicographic order, by degree) with one multiplication per monomial.
template <int D>
struct MonomialProducts {
  static constexpr int kMax = monomial_count(D, 4) + 1;
  std::array<int, kMax> parent{}, axis{};
  constexpr MonomialProducts() {
    std::array<int, kMax> last{};  // largest axis in the monomial's multiset
    int begin = 0, end = 1, n = 1;  // monomials of the previous degree: [begin, end)
    for (int deg = 1; deg <= 4; ++deg) {
      for (int k = begin; k < end; ++k)
        for (int a = (deg == 1 ? 0 : last[k]); a < D; ++a) {
          parent[n] = k;
          axis[n] = a;
          last[n] = a;
          ++n;
        }
      begin = end;
      end = n;
    }
  }
};

// Pivots of the normal equations below this fraction of the largest (as |R_kk| of the QR,
// i.e. square roots of the Cholesky pivots) hand the fit to the QR. The normal equations lose
// about cond(B)^2 eps: at this bound 1e-10 relative on the weights, far below any
// discretisation error, while a stencil this close to degenerate gets the QR's rank decision
// (rank_tolerance, 1e-7 by default): the normal equations never decide a stencil's order
// (docs/performance.md, "What was done, and what each paid", item 1).
constexpr double kNormalEquationsPivot = 1e-3;

// Loops over the compile-time monomial count are unrolled completely where M is small (GCC and
// Clang read this pragma; it changes no result).
#define LPM_UNROLL _Pragma("GCC unroll 12")

enum class NormalFit { done, needs_qr };

// The fit by normal equations G z = e_k, G = sum_j w_j phi_j phi_j^T (offsets scaled by h),
// with a symmetric-pivoting Cholesky factorisation; sizes fixed at compile time (M monomials of
// degree F..P). Row r is w_j phi_j . z_k factor. Returns needs_qr when a pivot is below
// kNormalEquationsPivot of the largest (then nothing was written).
template <int D, int P, int F>
NormalFit fit_normal_equations(std::span<const Vec<D>> offsets, const WlsOptions& options,
                               std::span<const int> solution_rows, double* rows) {
  constexpr int M = monomial_count(D, P) + (F == 0 ? 1 : 0);
  constexpr int first = F == 0 ? 0 : 1;  // monomial index of column 0
  static constexpr MonomialProducts<D> products;
  const auto& mono = monomials<D>();
  const int n = static_cast<int>(offsets.size());
  double h = 0.0;
  for (const auto& d : offsets) h = std::max(h, d.squaredNorm());
  h = std::sqrt(h);
  if (!(h > 0.0)) return NormalFit::needs_qr;
  const double inv_h = 1.0 / h;
  const double param = effective_weight_param(options);
  const bool uniform = options.weight == WeightKind::uniform;
  // Monomials of every point, kept for the rows; G (full, symmetric).
  std::array<std::array<double, M>, max_stencil_size<D>()> phi;
  std::array<double, max_stencil_size<D>()> w;
  std::array<std::array<double, M>, M> G{};
  for (int j = 0; j < n; ++j) {
    const Vec<D> q = offsets[j] * inv_h;
    std::array<double, monomial_count(D, P) + 1> all;
    all[0] = 1.0;
    for (int k = 1; k <= monomial_count(D, P); ++k) all[k] = all[products.parent[k]] * q[products.axis[k]];
    for (int k = 0; k < M; ++k) phi[j][k] = all[first + k];
    double wj = 1.0;
    if (!uniform) {  // squared from its root, as the QR path's rows are weighted
      const double sw = std::sqrt(kernel(options.weight, param, q.norm()));
      wj = sw * sw;
    }
    w[j] = wj;
    LPM_UNROLL
    for (int a = 0; a < M; ++a) {
      const double wa = wj * phi[j][a];
      LPM_UNROLL
      for (int b = 0; b <= a; ++b) G[a][b] += wa * phi[j][b];
    }
  }
  for (int a = 0; a < M; ++a)
    for (int b = a + 1; b < M; ++b) G[a][b] = G[b][a];
  // P^T G P = L L^T (L in G's lower triangle), pivoting on the largest remaining diagonal: the
  // QR's column choice.
  std::array<int, M> perm;
  for (int k = 0; k < M; ++k) perm[k] = k;
  double d_max = 0.0;
  for (int k = 0; k < M; ++k) {
    int p = k;
    for (int i = k + 1; i < M; ++i)
      if (G[i][i] > G[p][p]) p = i;
    if (p != k) {
      std::swap(G[k], G[p]);
      for (int i = 0; i < M; ++i) std::swap(G[i][k], G[i][p]);
      std::swap(perm[k], perm[p]);
    }
    const double d = G[k][k];
    if (k == 0) d_max = d;
    if (!(d > kNormalEquationsPivot * kNormalEquationsPivot * d_max)) return NormalFit::needs_qr;
    const double l = std::sqrt(d);
    G[k][k] = l;
    const double inv_l = 1.0 / l;
    for (int i = k + 1; i < M; ++i) G[i][k] *= inv_l;
    LPM_UNROLL
    for (int i = k + 1; i < M; ++i) {
      LPM_UNROLL
      for (int j = k + 1; j <= i; ++j) G[i][j] -= G[i][k] * G[j][k];
    }
    LPM_UNROLL
    for (int i = k + 1; i < M; ++i) {
      LPM_UNROLL
      for (int j = i + 1; j < M; ++j) G[i][j] = G[j][i];
    }
  }
  std::array<int, M> position;  // of each monomial in the pivoted order
  for (int i = 0; i < M; ++i) position[perm[i]] = i;
  for (std::size_t r = 0; r < solution_rows.size(); ++r) {
    const int k = solution_rows[r];
    if (k >= M) continue;
    // z = P L^-T L^-1 P^T e_k.
    std::array<double, M> y{};
    const int start = position[k];
    y[start] = 1.0;
    for (int i = start; i < M; ++i) {
      double v = y[i];
      for (int j = start; j < i; ++j) v -= G[i][j] * y[j];
      y[i] = v / G[i][i];
    }
    for (int i = M - 1; i >= 0; --i) {
      double v = y[i];
      for (int j = i + 1; j < M; ++j) v -= G[j][i] * y[j];
      y[i] = v / G[i][i];
    }
    std::array<double, M> z;
    for (int i = 0; i < M; ++i) z[perm[i]] = y[i];
    const int g = first + k;
    double factor = mono.factorial[g];
    for (int e = 0; e < mono.degree[g]; ++e) factor *= inv_h;
    double* row = rows + r * static_cast<std::size_t>(n);
    for (int j = 0; j < n; ++j) {
      double v = 0.0;
      LPM_UNROLL
      for (int a = 0; a < M; ++a) v += phi[j][a] * z[a];
      row[j] = w[j] * v * factor;
    }
  }
  return NormalFit::done;
}

// The normal equations of fit_normal_equations (first degree 1) for the stencils of a FitBatch
// at once, lane l the l-th stencil: every step is a loop over the lanes, which the compiler
// vectorises; a lane's points past its own count get weight 0. The Cholesky factorisation is not
// pivoted (pivoting would differ between lanes): a pivot below kNormalEquationsPivot^2 of the
// lane's largest diagonal entry leaves the lane to the scalar path, a test at least as strict as
// the pivoted one (the current pivot is never above the largest remaining diagonal). Returns the
// lanes done.
// Clones for AVX-512 and AVX2 beside the baseline, chosen at load time by the CPU (GCC on x86-64).
// Fit.cpp is compiled with -ffp-contract=off (src/wls/CMakeLists.txt): every clone then does the
// same IEEE operations per lane, so the weights are the same bits on every machine.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define LPM_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define LPM_SIMD_CLONES
#endif

// kFitLanes doubles as one value (GCC/Clang vector extension): arithmetic is lane by lane, one
// vector instruction where the target has them.
using Lanes = double __attribute__((vector_size(kFitLanes * sizeof(double))));
using LaneMask = decltype(Lanes{} < Lanes{});

template <int D, int P>
LPM_SIMD_CLONES unsigned fit_batch_kernel(FitBatch<D>& batch, const WlsOptions& options,
                                          std::span<const int> solution_rows) {
  constexpr int L = kFitLanes;
  constexpr int M = monomial_count(D, P);
  constexpr int T = M * (M + 1) / 2;
  constexpr auto tri = [](int a, int b) { return a * (a + 1) / 2 + b; };  // a >= b
  static constexpr MonomialProducts<D> products;
  const auto& mono = monomials<D>();
  const int* n = batch.n;
  Lanes count{};
  int n_max = 0;
  for (int l = 0; l < L; ++l) {
    const bool used = l < batch.lanes && n[l] >= M && n[l] <= kBatchPoints;
    count[l] = used ? n[l] : 0.0;
    n_max = std::max(n_max, used ? n[l] : 0);
  }
  if (n_max == 0) return 0;
  const Lanes zero{}, one = zero + 1.0;
  // Offsets scaled by the farthest point of each lane; points past a lane's count are 0, weight 0.
  Lanes q[kBatchPoints][D], w[kBatchPoints];
  Lanes h2{};
  for (int j = 0; j < n_max; ++j) {
    const LaneMask in = zero + j < count;
    Lanes r2{};
    for (int a = 0; a < D; ++a) {
      Lanes dj;
      std::memcpy(&dj, batch.d[j][a], sizeof dj);
      q[j][a] = in ? dj : zero;
      r2 += q[j][a] * q[j][a];
    }
    h2 = r2 > h2 ? r2 : h2;
    w[j] = in ? one : zero;
  }
  Lanes h, ok;
  for (int l = 0; l < L; ++l) h[l] = std::sqrt(h2[l]);
  ok = h > zero ? one : zero;
  const Lanes inv_h = one / (h > zero ? h : one);
  for (int j = 0; j < n_max; ++j)
    for (int a = 0; a < D; ++a) q[j][a] *= inv_h;
  if (options.weight != WeightKind::uniform) {  // squared from its root, as the QR path's rows are weighted
    const double param = effective_weight_param(options);
    for (int j = 0; j < n_max; ++j)
      for (int l = 0; l < L; ++l) {
        if (w[j][l] == 0.0) continue;
        double r2 = 0.0;
        for (int a = 0; a < D; ++a) r2 += q[j][a][l] * q[j][a][l];
        const double sw = std::sqrt(kernel(options.weight, param, std::sqrt(r2)));
        w[j][l] = sw * sw;
      }
  }
  auto monomials_at = [&](int j, Lanes (&phi)[M + 1]) {
    phi[0] = one;
    LPM_UNROLL
    for (int k = 1; k <= M; ++k) phi[k] = phi[products.parent[k]] * q[j][products.axis[k]];
  };
  Lanes G[T] = {};
  for (int j = 0; j < n_max; ++j) {
    Lanes phi[M + 1];
    monomials_at(j, phi);
    LPM_UNROLL
    for (int a = 0; a < M; ++a) {
      const Lanes wa = w[j] * phi[a + 1];
      LPM_UNROLL
      for (int b = 0; b <= a; ++b) G[tri(a, b)] += wa * phi[b + 1];
    }
  }
  Lanes d_max{};
  for (int a = 0; a < M; ++a) d_max = G[tri(a, a)] > d_max ? G[tri(a, a)] : d_max;
  const double tol = kNormalEquationsPivot * kNormalEquationsPivot;
  LPM_UNROLL
  for (int k = 0; k < M; ++k) {
    const Lanes d = G[tri(k, k)];
    ok = (ok > zero) & (d > tol * d_max) ? one : zero;
    const Lanes safe = ok > zero ? d : one;
    Lanes root;
    for (int l = 0; l < L; ++l) root[l] = std::sqrt(safe[l]);
    G[tri(k, k)] = root;
    const Lanes inv = one / root;
    for (int i = k + 1; i < M; ++i) G[tri(i, k)] *= inv;
    for (int i = k + 1; i < M; ++i)
      for (int j = k + 1; j <= i; ++j) G[tri(i, j)] -= G[tri(i, k)] * G[tri(j, k)];
  }
  unsigned done = 0;
  for (int l = 0; l < L; ++l)
    if (ok[l] > 0.0) done |= 1u << l;
  if (done == 0) return 0;
  double v[kBatchPoints][L];
  for (std::size_t r = 0; r < solution_rows.size(); ++r) {
    const int kr = solution_rows[r];
    if (kr < 0 || kr >= M) continue;
    // z = G^-1 e_kr = L^-T L^-1 e_kr.
    Lanes z[M];
    for (int i = 0; i < kr; ++i) z[i] = zero;
    z[kr] = one / G[tri(kr, kr)];
    for (int i = kr + 1; i < M; ++i) {
      Lanes t = zero;
      for (int j = kr; j < i; ++j) t -= G[tri(i, j)] * z[j];
      z[i] = t / G[tri(i, i)];
    }
    for (int i = M - 1; i >= 0; --i) {
      Lanes t = z[i];
      for (int j = i + 1; j < M; ++j) t -= G[tri(j, i)] * z[j];
      z[i] = t / G[tri(i, i)];
    }
    const int g = 1 + kr;
    Lanes factor = zero + mono.factorial[g];
    for (int e = 0; e < mono.degree[g]; ++e) factor *= inv_h;
    for (int j = 0; j < n_max; ++j) {
      Lanes phi[M + 1];
      monomials_at(j, phi);
      Lanes t = zero;
      LPM_UNROLL
      for (int a = 0; a < M; ++a) t += phi[a + 1] * z[a];
      const Lanes out = w[j] * t * factor;
      std::memcpy(v[j], &out, sizeof out);
    }
    for (int l = 0; l < L; ++l) {
      if (!(done >> l & 1u)) continue;
      double* row = batch.rows[l] + r * static_cast<std::size_t>(n[l]);
      for (int j = 0; j < n[l]; ++j) row[j] = v[j][l];
    }
  }
  return done;
}

template <int D, int F>
NormalFit fit_normal_equations(int order, std::span<const Vec<D>> offsets, const WlsOptions& options,
                               std::span<const int> solution_rows, double* rows) {
  switch (order) {
    case 1: return fit_normal_equations<D, 1, F>(offsets, options, solution_rows, rows);
    case 2: return fit_normal_equations<D, 2, F>(offsets, options, solution_rows, rows);
    case 3: return fit_normal_equations<D, 3, F>(offsets, options, solution_rows, rows);
    default: return fit_normal_equations<D, 4, F>(offsets, options, solution_rows, rows);
  }
}

}  // namespace

template <int D>
bool fit_at_order(FitScratch<D>& s, std::span<const Vec<D>> offsets, int order, int first_degree,
                  const WlsOptions& options, std::span<const int> solution_rows, double* rows) {
  const auto& mono = monomials<D>();
  const int m = mono.end_of_degree[order] - (first_degree == 0 ? 0 : mono.end_of_degree[0]);
  if (static_cast<int>(offsets.size()) < m) return false;
  const NormalFit fast = first_degree == 0
                             ? fit_normal_equations<D, 0>(order, offsets, options, solution_rows, rows)
                             : fit_normal_equations<D, 1>(order, offsets, options, solution_rows, rows);
  if (fast == NormalFit::done) {
    ++s.normal_equation_fits;
    return true;
  }
  ++s.qr_fits;
  return fit_at_order_qr(s, offsets, order, first_degree, options, solution_rows, rows);
}

template <int D>
unsigned fit_at_order_batch(FitScratch<D>& s, int order, FitBatch<D>& batch, const WlsOptions& options,
                            std::span<const int> solution_rows) {
  unsigned done = 0;
  if constexpr (D == 1) {
    switch (order) {
      case 1: done = fit_batch_kernel<1, 1>(batch, options, solution_rows); break;
      case 2: done = fit_batch_kernel<1, 2>(batch, options, solution_rows); break;
      case 3: done = fit_batch_kernel<1, 3>(batch, options, solution_rows); break;
      case 4: done = fit_batch_kernel<1, 4>(batch, options, solution_rows); break;
      default: break;
    }
  } else if constexpr (D == 2) {
    switch (order) {
      case 1: done = fit_batch_kernel<2, 1>(batch, options, solution_rows); break;
      case 2: done = fit_batch_kernel<2, 2>(batch, options, solution_rows); break;
      case 3: done = fit_batch_kernel<2, 3>(batch, options, solution_rows); break;
      default: break;
    }
  } else {
    switch (order) {
      case 1: done = fit_batch_kernel<3, 1>(batch, options, solution_rows); break;
      case 2: done = fit_batch_kernel<3, 2>(batch, options, solution_rows); break;
      default: break;
    }
  }
  s.normal_equation_fits += std::popcount(done);
  return done;
}

template <int D>
void fit_linear_min_norm(FitScratch<D>& s, std::span<const Vec<D>> offsets, const WlsOptions& options,
                         std::span<const int> solution_rows, double* rows) {
  const auto& mono = monomials<D>();
  const int n = static_cast<int>(offsets.size());
  const double h = factorise(s, offsets, mono.end_of_degree[0], mono.end_of_degree[1], options);
  if (h == 0.0) {
    for (std::size_t r = 0; r < solution_rows.size(); ++r)
      if (solution_rows[r] < D) std::fill(rows + r * n, rows + (r + 1) * n, 0.0);
    return;
  }
  // pinv(B) = P pinv(R) Q^T with R padded to D x D; the SVD of that tiny R gives pinv(R).
  const int top = std::min(n, D);
  Eigen::Matrix<double, D, D> R = Eigen::Matrix<double, D, D>::Zero();
  R.topRows(top) = s.qr.matrixQR().topRows(top).template triangularView<Eigen::Upper>();
  Eigen::Matrix<double, D, D> pinv_R;
  if constexpr (D == 1) {
    // A nonzero offset makes the 1D linear fit full-rank; only h = 0 (handled above) is singular.
    pinv_R(0, 0) = 1.0 / R(0, 0);
  } else {
    Eigen::JacobiSVD<Eigen::Matrix<double, D, D>> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    Eigen::Matrix<double, D, 1> inv = Eigen::Matrix<double, D, 1>::Zero();
    for (int a = 0; a < D; ++a)
      if (sv(a) > options.rank_tolerance * sv(0)) inv(a) = 1.0 / sv(a);
    pinv_R = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
  }
  for (std::size_t r = 0; r < solution_rows.size(); ++r) {
    if (solution_rows[r] >= D) continue;
    s.y.setZero(n);
    const int sigma = column_position(s, solution_rows[r]);
    for (int a = 0; a < top; ++a) s.y(a) = pinv_R(sigma, a);
    write_row(s, n, 1.0 / h, rows + r * n);
  }
}

template <int D>
WlsWorkspace<D>::WlsWorkspace() : impl_(std::make_unique<Impl>()) {}
template <int D>
WlsWorkspace<D>::~WlsWorkspace() = default;
template <int D>
WlsWorkspace<D>::WlsWorkspace(WlsWorkspace&&) noexcept = default;
template <int D>
WlsWorkspace<D>& WlsWorkspace<D>::operator=(WlsWorkspace&&) noexcept = default;

template <int D>
int fit_derivatives(std::span<const Vec<D>> offsets, const WlsOptions& options, WlsWorkspace<D>& workspace,
                    std::span<double> rows) {
  validate(options, D);
  const int n = static_cast<int>(offsets.size());
  const int n_rows = derivative_row_count(D, options.second_derivatives);
  if (n > max_stencil_size<D>()) throw std::invalid_argument("fit_derivatives: too many stencil points");
  if (rows.size() < static_cast<std::size_t>(n_rows) * n) throw std::invalid_argument("fit_derivatives: rows too short");
  std::fill(rows.begin(), rows.begin() + static_cast<std::size_t>(n_rows) * n, 0.0);
  auto& s = workspace.impl().fit;
  std::array<int, 9> all_rows;
  for (int r = 0; r < n_rows; ++r) all_rows[r] = r;
  const std::span<const int> solution_rows(all_rows.data(), n_rows);
  for (int p = options.order; p >= 1; --p)
    if (fit_at_order(s, offsets, p, 1, options, solution_rows, rows.data())) return p;
  if (n > 0) fit_linear_min_norm(s, offsets, options, solution_rows, rows.data());
  return 0;
}

constexpr int kValueRow = 0;  // the constant monomial's coefficient

template <int D>
int fit_value(std::span<const Vec<D>> offsets, const WlsOptions& options, WlsWorkspace<D>& workspace,
              std::span<double> weights) {
  validate(options, D);
  const int n = static_cast<int>(offsets.size());
  if (n > max_stencil_size<D>()) throw std::invalid_argument("fit_value: too many stencil points");
  if (weights.size() < static_cast<std::size_t>(n)) throw std::invalid_argument("fit_value: weights too short");
  if (n == 0) return -1;
  auto& s = workspace.impl().fit;
  for (int p = options.order; p >= 1; --p)
    if (fit_at_order(s, offsets, p, 0, options, std::span<const int>(&kValueRow, 1), weights.data())) return p;
  // Weighted mean; coincident points (all offsets zero) share equally.
  double h = 0.0;
  for (const auto& d : offsets) h = std::max(h, d.norm());
  const double param = effective_weight_param(options);
  double total = 0.0;
  for (int j = 0; j < n; ++j) {
    weights[j] = h > 0.0 ? kernel(options.weight, param, offsets[j].norm() / h) : 1.0;
    if (!std::isfinite(weights[j])) weights[j] = 0.0;
    total += weights[j];
  }
  if (!(total > 0.0)) {
    std::fill(weights.begin(), weights.begin() + n, 1.0);
    total = n;
  }
  for (int j = 0; j < n; ++j) weights[j] /= total;
  return 0;
}

#define LPM_WLS_FIT_INSTANTIATE(D)                                                                            \
  template class WlsWorkspace<D>;                                                                            \
  template bool fit_at_order<D>(FitScratch<D>&, std::span<const Vec<D>>, int, int, const WlsOptions&,      \
                                std::span<const int>, double*);                                              \
  template unsigned fit_at_order_batch<D>(FitScratch<D>&, int, FitBatch<D>&, const WlsOptions&,            \
                                          std::span<const int>);                                             \
  template void fit_linear_min_norm<D>(FitScratch<D>&, std::span<const Vec<D>>, const WlsOptions&,          \
                                       std::span<const int>, double*);                                       \
  template int fit_derivatives<D>(std::span<const Vec<D>>, const WlsOptions&, WlsWorkspace<D>&,              \
                                  std::span<double>);                                                        \
  template int fit_value<D>(std::span<const Vec<D>>, const WlsOptions&, WlsWorkspace<D>&, std::span<double>);

LPM_WLS_FIT_INSTANTIATE(1)
LPM_WLS_FIT_INSTANTIATE(2)
LPM_WLS_FIT_INSTANTIATE(3)

}  // namespace lpm
