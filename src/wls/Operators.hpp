#pragma once
// WLS derivative operators for all particles and one stencil: built once per particle as weight
// rows (CSR), applied to any number of fields as a short dot product d_i = sum_j w_ij (f_j - f_i).
//
// Stencil selection for query i (candidates from the NeighborList, offsets by box.displacement):
//   1. Candidates closer than 1e-10 of the farthest candidate are coincident: ignored, counted.
//   2. Eligible points: central - all; one_sided(axis, side) - side*d[axis] > 0 and within the
//      cone (angle to the axis <= cone_half_angle); upwind_biased - one_sided on the upwind side,
//      plus (orders 3, 4) the same rule on the other side for the few points across.
//   3. Balance: eligible points are grouped by the signs (-, 0, +) of their transverse offsets
//      (all offsets for central: quadrants/octants and the axes between them); groups give their
//      nearest point in turn (round k takes every group's k-th nearest, in distance order) until
//      the target size (Options.hpp) is met; points tied in round and distance with the last one
//      are all kept, so symmetric lattices give symmetric stencils.
//   4. Fewer points than the minimum, or a rank-deficient fit: grow - widen the cone to the
//      half-space, then double the target; still failing: lower the order and start again.
//      Order 0 is the minimum-norm linear fit (Fit.hpp), or an empty row when no point is eligible.
//   order_used records the order obtained per particle; count_orders() tallies it.
//
// Fits: each block of 8 queries has the first stencils of a set (requested order, first growth
// attempt) fitted together (fit_at_order_batch, FitCore.hpp: SIMD lanes across queries, unpivoted
// normal equations); a query whose batched fit is not done takes the path of steps 1-4 alone.
// Lanes are independent, so a query's weights do not depend on the others of its block.
//
// Threads: build_operator_sets into an OperatorBuildScratch cuts the queries into one range per
// OpenMP thread, each built with its own workspace into its own part, then copied into place.
// A query's rows depend only on its own candidates, so the result is bit-identical for any
// thread count.
// Allocation: the fit itself allocates nothing (Fit.hpp); building into existing sets reuses
// their storage (and the scratch's), so a build per step allocates only when stencils grow;
// the candidate scratch grows only when a neighbour list is longer than every earlier one.
#include <array>
#include <cassert>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "geometry/Box.hpp"
#include "geometry/NoInitVector.hpp"
#include "geometry/Vec.hpp"
#include "neighbors/NeighborList.hpp"
#include "wls/Fit.hpp"
#include "wls/Options.hpp"

namespace lpm {

enum class Derivative : int { x, y, z, xx, xy, xz, yy, yz, zz };

constexpr Derivative first_derivative(int axis) { return static_cast<Derivative>(axis); }

constexpr Derivative second_derivative(int a, int b) {
  if (a > b) std::swap(a, b);
  constexpr Derivative table[3][3] = {{Derivative::xx, Derivative::xy, Derivative::xz},
                                      {Derivative::xy, Derivative::yy, Derivative::yz},
                                      {Derivative::xz, Derivative::yz, Derivative::zz}};
  return table[a][b];
}

// Row of a derivative in a D-dimensional operator set, -1 if it has no meaning in D dimensions.
template <int D>
constexpr int row_of(Derivative which) {
  const int w = static_cast<int>(which);
  if (w < 3) return w < D ? w : -1;
  constexpr int pair[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  const int a = pair[w - 3][0], b = pair[w - 3][1];
  if (b >= D) return -1;
  return D + a * D - a * (a - 1) / 2 + (b - a);
}

// Inverse of row_of: the derivative held by row r of a D-dimensional operator set.
template <int D>
constexpr Derivative derivative_of_row(int row) {
  if (row < D) return first_derivative(row);
  int r = row - D;
  for (int a = 0; a < D; ++a)
    for (int b = a; b < D; ++b)
      if (r-- == 0) return second_derivative(a, b);
  return Derivative::x;  // not a row of a D-dimensional set
}

template <int D>
struct WlsOperators {
  Stencil stencil{};
  int order = 0;   // requested
  int n_rows = 0;  // derivative_row_count(D, second derivatives requested), or 1-2 with axis_rows_only
  // Row of each Derivative (indexed by the enum) in the weight blocks, -1 when not built;
  // row_of<D> unless the set was built with axis_rows_only.
  std::array<std::int8_t, 9> row = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  // Query i uses neighbors[offsets[i] .. offsets[i+1]); its weights are the n_rows x len block
  // starting at weights[offsets[i] * n_rows], row-major (one contiguous row per derivative).
  std::vector<Index> offsets{0};
  NoInitVector<Index> neighbors;
  NoInitVector<double> weights;
  std::vector<std::int8_t> order_used;
  std::size_t coincident_ignored = 0;  // candidate pairs dropped as duplicate positions
  // Full-rank fits tried (every order and stencil growth) by the normal equations, and those
  // handed to the pivoting QR because the stencil was nearly degenerate (Fit.cpp).
  std::int64_t normal_equation_fits = 0, qr_fits = 0;

  std::size_t size() const { return offsets.size() - 1; }
  std::span<const Index> neighbors_of(std::size_t i) const {
    return {neighbors.data() + offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i])};
  }
  std::span<const double> weights_of(std::size_t i, int row) const {
    const std::size_t len = static_cast<std::size_t>(offsets[i + 1] - offsets[i]);
    return {weights.data() + static_cast<std::size_t>(offsets[i]) * n_rows + row * len, len};
  }
};

// Operators for queries [first, last) (query i is source i; positions may extend past the
// queries with ghosts). Throws std::invalid_argument for bad options or indices.
template <int D>
WlsOperators<D> build_operators(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                                const WlsOptions& options, std::size_t first, std::size_t last);

// All queries of the neighbour list.
template <int D>
WlsOperators<D> build_operators(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                                const WlsOptions& options);

// Several stencils at once (e.g. all one-sided directions): candidates are gathered once per
// particle and shared; options.stencil is ignored, set k uses stencils[k].
template <int D>
std::vector<WlsOperators<D>> build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors,
                                                 const Box<D>& box, const WlsOptions& options,
                                                 std::span<const Stencil> stencils, std::size_t first,
                                                 std::size_t last);
template <int D>
std::vector<WlsOperators<D>> build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors,
                                                 const Box<D>& box, const WlsOptions& options,
                                                 std::span<const Stencil> stencils);

// Per-thread parts and workspaces of the building overload below, kept between builds.
template <int D>
struct OperatorBuildScratch {
  std::vector<std::vector<WlsOperators<D>>> parts;  // [thread][stencil]
  std::vector<WlsWorkspace<D>> workspaces;
};

// As above for all queries, into `sets` (resized to stencils.size(); storage reused), threaded.
template <int D>
void build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                         const WlsOptions& options, std::span<const Stencil> stencils,
                         std::vector<WlsOperators<D>>& sets, OperatorBuildScratch<D>& scratch);

// As above with options of their own per set (each with its stencil; orders may differ): the
// candidates of a query are gathered once for all of them.
template <int D>
void build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                         std::span<const WlsOptions> per_stencil, std::vector<WlsOperators<D>>& sets,
                         OperatorBuildScratch<D>& scratch);

// Refits every query's weights at `positions` (the sets' index space: fluid then images) on the
// points and at the order of the sets' build (built with per_stencil), so that the stencils' membership
// is kept and only the weights follow the particles: at the build's positions the weights are the
// build's (bit for bit where the build fitted its first stencil in a batch, to round-off where it
// grew the stencil or lowered the order). Threaded like the build, bit-identical for any thread
// count. Returns the number
// of fits rank-deficient at their order on the new positions (their rows are zero: the caller
// rebuilds). Throws std::invalid_argument when the options do not match the sets or a point is out
// of range.
template <int D>
std::int64_t refit_operator_sets(std::span<const Vec<D>> positions, const Box<D>& box,
                                 std::span<const WlsOptions> per_stencil, std::vector<WlsOperators<D>>& sets,
                                 OperatorBuildScratch<D>& scratch);

// x+, x-, y+, y-, z+, z- (the first 2 dim of them) of one_sided or upwind_biased kind.
std::vector<Stencil> one_sided_stencils(int dim, StencilKind kind = StencilKind::one_sided);

// Appends the rows of a later query range (built with the same options).
template <int D>
void append_rows(WlsOperators<D>& into, const WlsOperators<D>& rows);

// counts[k] = number of particles whose fit reached order k (0..4).
template <int D>
std::array<std::size_t, 5> count_orders(const WlsOperators<D>& ops);

// Derivative at query i; f is indexed like the source positions (fluid then ghosts).
template <int D>
inline double apply(const WlsOperators<D>& ops, Derivative which, std::size_t i, std::span<const double> f) {
  const int row = ops.row[static_cast<int>(which)];
  assert(row >= 0 && row < ops.n_rows);
  const Index begin = ops.offsets[i];
  const std::size_t len = static_cast<std::size_t>(ops.offsets[i + 1] - begin);
  const double* w = ops.weights.data() + static_cast<std::size_t>(begin) * ops.n_rows + row * len;
  const Index* nb = ops.neighbors.data() + begin;
  const double fi = f[i];
  double sum = 0.0;
  for (std::size_t k = 0; k < len; ++k) sum += w[k] * (f[nb[k]] - fi);
  return sum;
}

// Every row at query i in one pass over its weight block: out[r] = derivative of row r.
template <int D>
inline void apply_all(const WlsOperators<D>& ops, std::size_t i, std::span<const double> f, std::span<double> out) {
  assert(out.size() >= static_cast<std::size_t>(ops.n_rows));
  const Index begin = ops.offsets[i];
  const std::size_t len = static_cast<std::size_t>(ops.offsets[i + 1] - begin);
  const double* w = ops.weights.data() + static_cast<std::size_t>(begin) * ops.n_rows;
  const Index* nb = ops.neighbors.data() + begin;
  const double fi = f[i];
  for (int r = 0; r < ops.n_rows; ++r) out[r] = 0.0;
  for (std::size_t k = 0; k < len; ++k) {
    const double df = f[nb[k]] - fi;
    for (int r = 0; r < ops.n_rows; ++r) out[r] += w[r * len + k] * df;
  }
}

// out[i * n_rows + r] = row r at query i, for every query; out.size() must be size() * n_rows.
template <int D>
void apply_all(const WlsOperators<D>& ops, std::span<const double> f, std::span<double> out);

// out[i] = derivative at every query; out.size() must equal ops.size(). Throws
// std::invalid_argument when the derivative was not built.
template <int D>
void apply(const WlsOperators<D>& ops, Derivative which, std::span<const double> f, std::span<double> out);

}  // namespace lpm
