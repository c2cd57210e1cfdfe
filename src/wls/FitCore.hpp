#pragma once
// Internal to lpm_wls: the workspace layout and the fit kernels shared by the single-point fit
// and the operator builder.
#include <Eigen/QR>
#include <cstdint>
#include <span>
#include <vector>

#include "wls/Fit.hpp"

namespace lpm {

template <int D>
struct FitScratch {
  static constexpr int kMaxPoints = max_stencil_size<D>();
  static constexpr int kMaxMonomials = monomial_count(D, 4) + 1;
  // Dynamic size with compile-time maxima: storage is inline, resizing never allocates.
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxPoints, kMaxMonomials>;
  using PointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPoints, 1>;

  Matrix B;
  Matrix Y;  // solution columns, one per derivative row
  PointVector sqrt_w, y;
  Eigen::ColPivHouseholderQR<Matrix> qr{kMaxPoints, kMaxMonomials};
  // Full-rank fits by the fixed-size normal equations, and those handed to the QR because a
  // pivot was small (nearly degenerate stencils); cumulative, read by the operator builder.
  std::int64_t normal_equation_fits = 0, qr_fits = 0;
};

template <int D>
struct Candidate {
  Index j;
  double r;
  Vec<D> d;
};

// The rule an eligible/round ordering was made for (Operators.cpp).
struct SelectionKey {
  bool central;
  int axis, side;
  double cos_cone;
  bool operator==(const SelectionKey&) const = default;
};

template <int D>
struct WlsWorkspace<D>::Impl {
  FitScratch<D> fit;
  // Stencil selection; reserved once, grown only if a neighbour list is longer than any before.
  std::vector<Candidate<D>> candidates;
  // The eligible candidates of a rule in round order (Operators.cpp, order_by_round); a one-sided
  // rule's pass orders both sides of its axis, into a pair of slots (2p: side +1, 2p + 1: side -1;
  // central: 2p). Two pairs, so that a cone and the half-space it grows to are both kept.
  struct RoundOrder {
    std::vector<int> eligible, eligible_rank, rank_start, by_round;
    int n_eligible = 0;  // valid entries of eligible, eligible_rank, by_round
    SelectionKey key{};
    bool valid = false;  // holds key's order for these candidates
  };
  std::array<RoundOrder, 4> orders;
  int next_pair = 0;  // the pair the next pass overwrites
  std::vector<int> chosen;
  std::vector<Vec<D>> offsets;
  std::vector<double> rows;
};

// Full-rank fit of monomials of degree first_degree..order (first_degree 0 or 1); output row r
// (n = offsets.size() entries) is solution row solution_rows[r] (coefficient of monomial
// first_degree-based index), left untouched when that index is >= M. False when there are fewer
// points than monomials or the fit is rank-deficient. Normal equations on fixed-size arrays
// (Cholesky with symmetric pivoting) when every pivot is clearly nonzero; otherwise the
// column-pivoting QR, whose rank test (rank_tolerance) decides whether the order is kept.
template <int D>
bool fit_at_order(FitScratch<D>& s, std::span<const Vec<D>> offsets, int order, int first_degree,
                  const WlsOptions& options, std::span<const int> solution_rows, double* rows);

// Up to kFitLanes stencils of one order, fitted together by fit_at_order_batch: lane l has n[l]
// offsets, d[j][axis][l] for j < n[l] (the kernel scales them in place), and gets its rows at
// rows[l] (row r from rows[l] + r n[l]).
inline constexpr int kFitLanes = 8;
inline constexpr int kBatchPoints = 32;
// Whether fit_at_order_batch takes stencils of this order (at most 10 monomials).
constexpr bool batch_fits(int dim, int order) { return order >= 1 && monomial_count(dim, order) <= 10; }

template <int D>
struct FitBatch {
  alignas(64) double d[kBatchPoints][D][kFitLanes];
  int n[kFitLanes];
  double* rows[kFitLanes];
  int lanes = 0;
};

// fit_at_order (first degree 1) on a batch, vectorised across its lanes (rows with a solution
// index >= M untouched). The normal equations without pivoting, so results agree with
// fit_at_order to round-off, not bit for bit. Returns the lanes done; the others (a small pivot,
// more than kBatchPoints points, fewer points than monomials, or an order with more than 10
// monomials: none done) are untouched and need fit_at_order.
template <int D>
unsigned fit_at_order_batch(FitScratch<D>& s, int order, FitBatch<D>& batch, const WlsOptions& options,
                            std::span<const int> solution_rows);

// Minimum-norm linear fit, for point sets that cannot support any full-rank fit: output row r
// is first derivative solution_rows[r], left untouched when that index is >= D.
template <int D>
void fit_linear_min_norm(FitScratch<D>& s, std::span<const Vec<D>> offsets, const WlsOptions& options,
                         std::span<const int> solution_rows, double* rows);

}  // namespace lpm
