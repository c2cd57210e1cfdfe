#include "wls/Operators.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "geometry/Threads.hpp"
#include "wls/FitCore.hpp"

namespace lpm {

namespace {

// Relative tolerances on unit-free quantities: sign and cone tests (so lattice points exactly on
// an axis or on the cone boundary are classified consistently), coincident points, and ties.
constexpr double kSignTolerance = 1e-10;
constexpr double kCoincident = 1e-10;
constexpr double kTie = 1e-9;

template <int D>
void gather(WlsWorkspace<D>& ws, std::span<const Vec<D>> x, const NeighborList& nl, const Box<D>& box,
            std::size_t i, std::size_t& coincident) {
  auto& c = ws.impl().candidates;
  c.clear();
  double r_far = 0.0;
  for (const Index j : nl.of(i)) {
    const Vec<D> d = box.displacement(x[i], x[j]);
    const double r = d.norm();
    r_far = std::max(r_far, r);
    c.push_back({j, r, d});
  }
  const auto kept = std::remove_if(c.begin(), c.end(), [&](const Candidate<D>& a) { return a.r <= kCoincident * r_far; });
  coincident += static_cast<std::size_t>(c.end() - kept);
  c.erase(kept, c.end());
  for (auto& o : ws.impl().orders) o.valid = false;
  // The list is sorted already by contract; insertion sort costs one pass then and keeps ties stable.
  for (std::size_t a = 1; a < c.size(); ++a)
    for (std::size_t b = a; b > 0 && c[b].r < c[b - 1].r; --b) std::swap(c[b], c[b - 1]);
}

struct Rule {
  bool central = true;
  int axis = 0;
  int side = 1;
  double cos_cone = 0.0;
};

// Both tests are evaluated without branches (& instead of &&, signs from comparisons): the
// candidates' signs are close to random, so branches on them are mispredicted half the time.
template <int D>
bool eligible(const Rule& rule, const Vec<D>& d, double r) {
  if (rule.central) return true;
  const double along = rule.side * d[rule.axis];
  return (along > kSignTolerance * r) & (along >= (rule.cos_cone - kSignTolerance) * r);
}

// Sign pattern (-, 0, +) of the offsets across the axis (all components for central).
template <int D>
int group_of(const Rule& rule, const Vec<D>& d, double r) {
  int g = 0;
  const double t = kSignTolerance * r;
  for (int a = 0; a < D; ++a) {
    if (!rule.central && a == rule.axis) continue;
    const int s = 1 + static_cast<int>(d[a] > t) - static_cast<int>(d[a] < -t);
    g = 3 * g + s;
  }
  return g;
}

// The eligible candidates of a rule in round order, into o: o.eligible (candidate positions),
// o.eligible_rank (round of each) and o.by_round (positions in eligible, by round, distance order
// within a round). A one-sided rule's pass does both sides of its axis at once (the sign groups
// leave the axis out, so they are the same for both), into the slots of pair `pair` (2 pair: side
// +1, 2 pair + 1: side -1).
template <int D>
void order_by_round(WlsWorkspace<D>& ws, const Rule& rule, int pair) {
  auto& w = ws.impl();
  const auto& c = w.candidates;
  const int n = static_cast<int>(c.size());
  const int sides = rule.central ? 1 : 2;
  for (int q = 0; q < sides; ++q) {
    auto& o = w.orders[2 * pair + q];
    // Sized to the candidates (grown only), filled by index: o.n_eligible entries are valid.
    if (static_cast<int>(o.eligible.size()) < n) {
      o.eligible.resize(n);
      o.eligible_rank.resize(n);
      o.by_round.resize(n);
    }
  }
  std::array<std::array<int, 27>, 2> group_size{};
  std::array<int, 2> count{}, rounds{};
  const Rule plus{rule.central, rule.axis, 1, rule.cos_cone}, minus{rule.central, rule.axis, -1, rule.cos_cone};
  for (int k = 0; k < n; ++k) {
    const int g = group_of(rule, c[k].d, c[k].r);
    for (int q = 0; q < sides; ++q) {
      // Written for every candidate, kept (count advanced) only for the eligible ones.
      auto& o = w.orders[2 * pair + q];
      const int in = static_cast<int>(eligible(q == 0 ? plus : minus, c[k].d, c[k].r));
      const int rank = group_size[q][g];
      group_size[q][g] = rank + in;
      o.eligible[count[q]] = k;
      o.eligible_rank[count[q]] = rank;
      count[q] += in;
      rounds[q] = std::max(rounds[q], in * (rank + 1));
    }
  }
  for (int q = 0; q < sides; ++q) {
    auto& o = w.orders[2 * pair + q];
    o.n_eligible = count[q];
    // Counting sort by round keeps distance order within a round.
    o.rank_start.assign(rounds[q] + 1, 0);
    for (int e = 0; e < count[q]; ++e) ++o.rank_start[o.eligible_rank[e] + 1];
    for (int r = 0; r < rounds[q]; ++r) o.rank_start[r + 1] += o.rank_start[r];
    for (int e = 0; e < count[q]; ++e) o.by_round[o.rank_start[o.eligible_rank[e]]++] = e;
    o.key = SelectionKey{rule.central, rule.axis, rule.central ? rule.side : (q == 0 ? 1 : -1), rule.cos_cone};
    o.valid = true;
  }
}

// Appends up to target (plus ties) eligible candidates to chosen, groups taking turns by distance.
// The round order depends only on the rule, so it is kept for the next call with the same rule
// on the same candidates (the order-1 and order-2 stencils of one side, and the other side).
template <int D>
void select_balanced(WlsWorkspace<D>& ws, const Rule& rule, int target) {
  auto& w = ws.impl();
  const auto& c = w.candidates;
  const SelectionKey key{rule.central, rule.axis, rule.side, rule.cos_cone};
  const int side = rule.central || rule.side > 0 ? 0 : 1;
  int pair = 0;
  while (pair < 2 && !(w.orders[2 * pair + side].valid && w.orders[2 * pair + side].key == key)) ++pair;
  if (pair == 2) {
    pair = w.next_pair;
    w.next_pair = 1 - pair;
    order_by_round(ws, rule, pair);
  }
  const auto& o = w.orders[2 * pair + side];
  const int capacity = max_stencil_size<D>() - static_cast<int>(w.chosen.size());
  const int available = o.n_eligible;
  int taken = std::min({target, available, capacity});
  if (taken > 0) {
    const int last = o.by_round[taken - 1];
    while (taken < std::min(available, capacity)) {
      const int next = o.by_round[taken];
      if (o.eligible_rank[next] != o.eligible_rank[last] ||
          c[o.eligible[next]].r > c[o.eligible[last]].r * (1.0 + kTie))
        break;
      ++taken;
    }
  }
  for (int t = 0; t < taken; ++t) w.chosen.push_back(o.eligible[o.by_round[t]]);
}

struct Attempt {
  double cos_cone;
  int scale;
};

// Growth sequence: the cone, the half-space, then the half-space with twice the points. Made
// once per set and build (the cone's cosine is a libm call), not per query.
struct Growth {
  std::array<Attempt, 3> tries;
  int count = 0;
};

Growth growth_of(const WlsOptions& o) {
  Growth g;
  if (o.stencil.kind == StencilKind::central) {
    g.tries[g.count++] = {0.0, 1};
    g.tries[g.count++] = {0.0, 2};
    return g;
  }
  const double cos_cone = std::cos(o.cone_half_angle_deg * std::numbers::pi / 180.0);
  if (o.cone_half_angle_deg < 90.0) g.tries[g.count++] = {cos_cone, 1};
  g.tries[g.count++] = {0.0, 1};
  g.tries[g.count++] = {0.0, 2};
  return g;
}

template <int D>
void select(WlsWorkspace<D>& ws, const WlsOptions& o, int order, const Attempt& attempt) {
  auto& w = ws.impl();
  w.chosen.clear();
  const Stencil& s = o.stencil;
  const int target = stencil_target(D, order, s.kind) * attempt.scale;
  if (s.kind == StencilKind::central) {
    select_balanced(ws, Rule{true, 0, 1, 0.0}, target);
    return;
  }
  const int across = s.kind == StencilKind::upwind_biased ? upwind_biased_across(D, order) * attempt.scale : 0;
  select_balanced(ws, Rule{false, s.axis, s.side, attempt.cos_cone}, target - across);
  if (across > 0) select_balanced(ws, Rule{false, s.axis, -s.side, attempt.cos_cone}, across);
}

// Fits query i (candidates gathered) into w.rows / w.chosen, growing its stencil along
// growth_of(o); returns the order reached.
template <int D>
int fit_query(WlsWorkspace<D>& ws, const WlsOptions& o, const Growth& growth, std::span<const int> solution_rows) {
  const int n_rows = static_cast<int>(solution_rows.size());
  auto& w = ws.impl();
  const std::array<Attempt, 3>& tries = growth.tries;
  const int n_tries = growth.count;
  auto load = [&](int order, const Attempt& a) {
    select(ws, o, order, a);
    w.offsets.clear();
    for (const int k : w.chosen) w.offsets.push_back(w.candidates[k].d);
    w.rows.assign(static_cast<std::size_t>(n_rows) * w.chosen.size(), 0.0);
  };
  for (int p = o.order; p >= 1; --p) {
    for (int t = 0; t < n_tries; ++t) {
      load(p, tries[t]);
      if (static_cast<int>(w.chosen.size()) < stencil_minimum(D, p)) continue;
      if (fit_at_order(w.fit, std::span<const Vec<D>>(w.offsets), p, 1, o, solution_rows, w.rows.data())) return p;
    }
  }
  load(1, tries[n_tries - 1]);
  if (!w.chosen.empty()) fit_linear_min_norm(w.fit, std::span<const Vec<D>>(w.offsets), o, solution_rows, w.rows.data());
  return 0;
}

// The rows a set stores: their fit solution indices (= row_of<D> of the full layout) and the
// Derivative -> row map. Returns the row count.
template <int D>
int row_layout(const WlsOptions& o, std::array<std::int8_t, 9>& row, std::array<int, 9>& solution_rows) {
  row.fill(-1);
  std::array<Derivative, 9> built{};
  int n = 0;
  if (o.axis_rows_only) {
    built[n++] = first_derivative(o.stencil.axis);
    if (o.second_derivatives) built[n++] = second_derivative(o.stencil.axis, o.stencil.axis);
  } else {
    for (int r = 0; r < derivative_row_count(D, o.second_derivatives); ++r) built[n++] = derivative_of_row<D>(r);
  }
  for (int r = 0; r < n; ++r) {
    row[static_cast<int>(built[r])] = static_cast<std::int8_t>(r);
    solution_rows[r] = row_of<D>(built[r]);
  }
  return n;
}

// `options` with each stencil in turn; the builders validate them.
std::vector<WlsOptions> per_stencil_options(const WlsOptions& options, std::span<const Stencil> stencils) {
  std::vector<WlsOptions> per_stencil;
  for (const auto& st : stencils) {
    per_stencil.push_back(options);
    per_stencil.back().stencil = st;
  }
  return per_stencil;
}

template <int D>
void check_range(std::span<const Vec<D>> positions, const NeighborList& neighbors, std::size_t first, std::size_t last) {
  if (first > last || last > neighbors.size() || last > positions.size())
    throw std::invalid_argument("build_operators: query range outside the neighbour list or positions");
  // Bounds first (a loop the compiler vectorises), the offending index only when they fail.
  const auto begin = neighbors.indices.begin() + neighbors.offsets[first];
  const auto end = neighbors.indices.begin() + neighbors.offsets[last];
  Index lo = 0, hi = 0;
  const std::int64_t count = end - begin;
#pragma omp parallel for reduction(min : lo) reduction(max : hi) schedule(static) if (count >= 64 * kMinParallelParticles)
  for (std::int64_t k = 0; k < count; ++k) {
    lo = std::min(lo, begin[k]);
    hi = std::max(hi, begin[k]);
  }
  if (lo >= 0 && static_cast<std::size_t>(hi) < positions.size()) return;
  for (auto it = begin; it != end; ++it)
    if (*it < 0 || static_cast<std::size_t>(*it) >= positions.size())
      throw std::invalid_argument("build_operators: neighbour index " + std::to_string(*it) + " out of range");
}

// What build_range holds for one query of a block until the block's fits are done.
struct PendingRows {
  std::vector<Index> neighbors;
  std::vector<double> weights;
  int order = 0;
  bool batched = false;  // waiting for the batched fit of its first stencil
};

// Rows of queries [first, last) into `sets` (offsets from 0), reusing their storage. Queries go
// in blocks of kFitLanes: each query's candidates are gathered once and every set's first stencil
// chosen (the requested order, the first growth attempt with at least the minimum of points:
// what fit_query fits first); those stencils are fitted together by fit_at_order_batch, and a
// query whose batched fit is not done (a small pivot) takes the full path of fit_query (pivoted
// normal equations, QR, growth, lower orders) as it would alone. Never throws for checked inputs, so it may run inside
// a parallel region.
template <int D>
void build_range(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                 std::span<const WlsOptions> per_stencil, std::size_t first, std::size_t last,
                 std::vector<WlsOperators<D>>& sets, WlsWorkspace<D>& ws) {
  const std::size_t n_queries = last - first;
  sets.resize(per_stencil.size());
  std::vector<std::array<int, 9>> solution_rows(sets.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    auto& ops = sets[s];
    ops.stencil = per_stencil[s].stencil;
    ops.order = per_stencil[s].order;
    ops.n_rows = row_layout<D>(per_stencil[s], ops.row, solution_rows[s]);
    const int n_rows = ops.n_rows;
    ops.coincident_ignored = 0;
    ops.normal_equation_fits = ops.qr_fits = 0;
    ops.offsets.assign(1, 0);
    ops.neighbors.clear();
    ops.weights.clear();
    ops.order_used.clear();
    const std::size_t expected = n_queries * stencil_target(D, ops.order, ops.stencil.kind);
    ops.offsets.reserve(n_queries + 1);
    ops.neighbors.reserve(expected);
    ops.weights.reserve(expected * n_rows);
    ops.order_used.reserve(n_queries);
  }
  auto& w = ws.impl();
  w.candidates.reserve(256);
  w.offsets.reserve(max_stencil_size<D>());
  w.chosen.reserve(max_stencil_size<D>());
  w.rows.reserve(static_cast<std::size_t>(max_stencil_size<D>()) * derivative_row_count(D, true));
  const std::size_t n_sets = sets.size();
  std::vector<std::unique_ptr<FitBatch<D>>> batches(n_sets);
  for (auto& b : batches) b = std::make_unique<FitBatch<D>>();
  std::vector<std::array<PendingRows, kFitLanes>> pending(n_sets);
  std::array<std::size_t, kFitLanes> coincident{};
  auto rows_of = [&](std::size_t s) {
    return std::span<const int>(solution_rows[s].data(), static_cast<std::size_t>(sets[s].n_rows));
  };
  std::vector<Growth> growth(n_sets);
  std::vector<int> minimum_points(n_sets);
  for (std::size_t s = 0; s < n_sets; ++s) {
    growth[s] = growth_of(per_stencil[s]);
    minimum_points[s] = stencil_minimum(D, per_stencil[s].order);
  }
  // The full path for query i and set s (candidates gathered), into `into`.
  auto fit_alone = [&](std::size_t s, PendingRows& into) {
    const std::int64_t normal_before = w.fit.normal_equation_fits, qr_before = w.fit.qr_fits;
    into.order = fit_query(ws, per_stencil[s], growth[s], rows_of(s));
    sets[s].normal_equation_fits += w.fit.normal_equation_fits - normal_before;
    sets[s].qr_fits += w.fit.qr_fits - qr_before;
    into.neighbors.clear();
    for (const int k : w.chosen) into.neighbors.push_back(w.candidates[k].j);
    into.weights.assign(w.rows.begin(), w.rows.end());
    into.batched = false;
  };
  for (std::size_t block = first; block < last; block += kFitLanes) {
    const int lanes = static_cast<int>(std::min<std::size_t>(kFitLanes, last - block));
    for (int l = 0; l < lanes; ++l) {
      coincident[l] = 0;
      gather(ws, positions, neighbors, box, block + l, coincident[l]);
      for (std::size_t s = 0; s < n_sets; ++s) {
        const WlsOptions& o = per_stencil[s];
        PendingRows& pr = pending[s][l];
        // The first growth attempt with enough points, the one fit_query would fit first.
        const std::array<Attempt, 3>& tries = growth[s].tries;
        const int n_tries = growth[s].count;
        const int minimum = minimum_points[s];
        int t = 0;
        for (; t < n_tries; ++t) {
          select(ws, o, o.order, tries[t]);
          if (static_cast<int>(w.chosen.size()) >= minimum) break;
        }
        const int n = static_cast<int>(w.chosen.size());
        if (!batch_fits(D, o.order) || t == n_tries || n > kBatchPoints) {
          fit_alone(s, pr);
          continue;
        }
        FitBatch<D>& b = *batches[s];
        pr.neighbors.clear();
        for (int k = 0; k < n; ++k) {
          const Candidate<D>& c = w.candidates[w.chosen[k]];
          pr.neighbors.push_back(c.j);
          for (int a = 0; a < D; ++a) b.d[k][a][l] = c.d[a];
        }
        pr.weights.assign(static_cast<std::size_t>(sets[s].n_rows) * n, 0.0);
        pr.order = o.order;
        pr.batched = true;
        b.n[l] = n;
        b.rows[l] = pr.weights.data();
      }
    }
    for (std::size_t s = 0; s < n_sets; ++s) {
      FitBatch<D>& b = *batches[s];
      b.lanes = lanes;
      for (int l = 0; l < lanes; ++l)
        if (!pending[s][l].batched) b.n[l] = 0;  // not a lane of this batch
      const std::int64_t normal_before = w.fit.normal_equation_fits;
      const unsigned done = fit_at_order_batch(w.fit, per_stencil[s].order, b, per_stencil[s], rows_of(s));
      sets[s].normal_equation_fits += w.fit.normal_equation_fits - normal_before;
      for (int l = 0; l < lanes; ++l) {
        if (!pending[s][l].batched || (done >> l & 1u)) continue;
        std::size_t ignored = 0;
        gather(ws, positions, neighbors, box, block + l, ignored);
        fit_alone(s, pending[s][l]);
      }
    }
    for (std::size_t s = 0; s < n_sets; ++s) {
      auto& ops = sets[s];
      for (int l = 0; l < lanes; ++l) {
        const PendingRows& pr = pending[s][l];
        ops.coincident_ignored += coincident[l];
        ops.order_used.push_back(static_cast<std::int8_t>(pr.order));
        ops.neighbors.insert(ops.neighbors.end(), pr.neighbors.begin(), pr.neighbors.end());
        ops.weights.insert(ops.weights.end(), pr.weights.begin(), pr.weights.end());
        ops.offsets.push_back(static_cast<Index>(ops.neighbors.size()));
      }
    }
  }
}

// The weights of queries [first, last) of `sets` refitted at `positions` on their own points and
// orders; returns the fits that are rank-deficient there (their rows are left zero).
template <int D>
std::int64_t refit_range(std::span<const Vec<D>> positions, const Box<D>& box, std::span<const WlsOptions> per_stencil,
                         std::vector<WlsOperators<D>>& sets, std::size_t first, std::size_t last, WlsWorkspace<D>& ws,
                         std::vector<std::array<std::int64_t, 2>>& fits) {
  auto& w = ws.impl();
  w.offsets.reserve(max_stencil_size<D>());
  auto batch = std::make_unique<FitBatch<D>>();
  std::int64_t failed = 0;
  for (std::size_t s = 0; s < sets.size(); ++s) {
    auto& ops = sets[s];
    const WlsOptions& o = per_stencil[s];
    std::array<int, 9> solution_rows;
    std::array<std::int8_t, 9> row;
    const int n_rows = row_layout<D>(o, row, solution_rows);
    const std::span<const int> rows(solution_rows.data(), static_cast<std::size_t>(n_rows));
    const std::int64_t normal_before = w.fit.normal_equation_fits, qr_before = w.fit.qr_fits;
    // Stencils of one order wait in lanes for a batched fit; what it leaves goes to the scalar fit.
    std::array<std::size_t, kFitLanes> lane_query{};
    int& lanes = batch->lanes;
    int lane_order = 0;
    auto offsets_of = [&](std::size_t i) {
      w.offsets.clear();
      for (const Index j : ops.neighbors_of(i)) w.offsets.push_back(box.displacement(positions[i], positions[j]));
      return std::span<const Vec<D>>(w.offsets);
    };
    auto scalar_fit = [&](std::span<const Vec<D>> d, int p, double* out) {
      if (!fit_at_order(w.fit, d, p, 1, o, rows, out)) {
        std::fill(out, out + d.size() * n_rows, 0.0);
        ++failed;
      }
    };
    auto flush = [&]() {
      const unsigned done = fit_at_order_batch(w.fit, lane_order, *batch, o, rows);
      for (int l = 0; l < lanes; ++l)
        if (!(done >> l & 1u)) scalar_fit(offsets_of(lane_query[l]), lane_order, batch->rows[l]);
      lanes = 0;
    };
    lanes = 0;
    for (std::size_t i = first; i < last; ++i) {
      const auto nb = ops.neighbors_of(i);
      double* out = ops.weights.data() + static_cast<std::size_t>(ops.offsets[i]) * n_rows;
      std::fill(out, out + nb.size() * n_rows, 0.0);
      if (nb.empty()) continue;
      const int p = ops.order_used[i];
      if (p >= 1 && nb.size() <= static_cast<std::size_t>(kBatchPoints)) {
        if (lanes > 0 && p != lane_order) flush();
        const Vec<D> xi = positions[i];
        for (std::size_t k = 0; k < nb.size(); ++k) {
          const Vec<D> d = box.displacement(xi, positions[nb[k]]);
          for (int a = 0; a < D; ++a) batch->d[k][a][lanes] = d[a];
        }
        lane_query[lanes] = i;
        batch->n[lanes] = static_cast<int>(nb.size());
        batch->rows[lanes] = out;
        lane_order = p;
        if (++lanes == kFitLanes) flush();
        continue;
      }
      if (p == 0)
        fit_linear_min_norm(w.fit, offsets_of(i), o, rows, out);
      else
        scalar_fit(offsets_of(i), p, out);
    }
    if (lanes > 0) flush();
    fits[s][0] += w.fit.normal_equation_fits - normal_before;
    fits[s][1] += w.fit.qr_fits - qr_before;
  }
  return failed;
}

}  // namespace

template <int D>
std::int64_t refit_operator_sets(std::span<const Vec<D>> positions, const Box<D>& box,
                                 std::span<const WlsOptions> per_stencil, std::vector<WlsOperators<D>>& sets,
                                 OperatorBuildScratch<D>& scratch) {
  if (per_stencil.size() != sets.size()) throw std::invalid_argument("refit_operator_sets: one option set per operator set");
  for (std::size_t s = 0; s < sets.size(); ++s) {
    validate(per_stencil[s], D);
    std::array<int, 9> solution_rows;
    std::array<std::int8_t, 9> row;
    if (row_layout<D>(per_stencil[s], row, solution_rows) != sets[s].n_rows || row != sets[s].row ||
        sets[s].size() != sets[0].size())
      throw std::invalid_argument("refit_operator_sets: the options are not those the sets were built with");
    for (const Index j : sets[s].neighbors)
      if (j < 0 || static_cast<std::size_t>(j) >= positions.size())
        throw std::invalid_argument("refit_operator_sets: stencil point " + std::to_string(j) + " out of range");
  }
  if (sets.empty()) return 0;
  const std::size_t n = sets[0].size();
  if (n > positions.size()) throw std::invalid_argument("refit_operator_sets: more queries than positions");
  const int threads = threads_for(n);
  if (scratch.workspaces.size() < static_cast<std::size_t>(threads)) scratch.workspaces.resize(threads);
  // [thread][set] = {normal-equation fits, QR fits}
  std::vector<std::vector<std::array<std::int64_t, 2>>> fits(threads, std::vector<std::array<std::int64_t, 2>>(sets.size()));
  std::int64_t failed = 0;
#pragma omp parallel num_threads(threads) reduction(+ : failed) if (threads > 1)
  {
    const int t = thread_index();
    const auto [first, last] = part_range(n, t, thread_count());
    failed += refit_range<D>(positions, box, per_stencil, sets, first, last, scratch.workspaces[t], fits[t]);
  }
  for (std::size_t s = 0; s < sets.size(); ++s) {
    sets[s].normal_equation_fits = sets[s].qr_fits = 0;
    for (int t = 0; t < threads; ++t) {
      sets[s].normal_equation_fits += fits[t][s][0];
      sets[s].qr_fits += fits[t][s][1];
    }
  }
  return failed;
}

template <int D>
std::vector<WlsOperators<D>> build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors,
                                                 const Box<D>& box, const WlsOptions& options,
                                                 std::span<const Stencil> stencils, std::size_t first,
                                                 std::size_t last) {
  const std::vector<WlsOptions> per_stencil = per_stencil_options(options, stencils);
  for (const auto& o : per_stencil) validate(o, D);
  check_range(positions, neighbors, first, last);
  std::vector<WlsOperators<D>> sets;
  if (stencils.empty()) return sets;
  WlsWorkspace<D> ws;
  build_range<D>(positions, neighbors, box, per_stencil, first, last, sets, ws);
  return sets;
}

template <int D>
void build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                         const WlsOptions& options, std::span<const Stencil> stencils,
                         std::vector<WlsOperators<D>>& sets, OperatorBuildScratch<D>& scratch) {
  const std::vector<WlsOptions> per_stencil = per_stencil_options(options, stencils);
  build_operator_sets<D>(positions, neighbors, box, std::span<const WlsOptions>(per_stencil), sets, scratch);
}

template <int D>
void build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                         std::span<const WlsOptions> per_stencil, std::vector<WlsOperators<D>>& sets,
                         OperatorBuildScratch<D>& scratch) {
  for (const auto& o : per_stencil) validate(o, D);
  const std::size_t n = neighbors.size();
  check_range(positions, neighbors, 0, n);
  sets.resize(per_stencil.size());
  if (per_stencil.empty()) return;
  const int threads = threads_for(n);
  if (scratch.workspaces.size() < static_cast<std::size_t>(threads)) scratch.workspaces.resize(threads);
  if (threads == 1) {
    build_range<D>(positions, neighbors, box, per_stencil, 0, n, sets, scratch.workspaces[0]);
    return;
  }
  if (scratch.parts.size() < static_cast<std::size_t>(threads)) scratch.parts.resize(threads);
#pragma omp parallel num_threads(threads)
  {
    const int t = thread_index();
    const auto [first, last] = part_range(n, t, thread_count());
    build_range<D>(positions, neighbors, box, per_stencil, first, last, scratch.parts[t], scratch.workspaces[t]);
#pragma omp barrier
#pragma omp single
    for (std::size_t s = 0; s < sets.size(); ++s) {
      auto& ops = sets[s];
      ops.stencil = per_stencil[s].stencil;
      ops.order = per_stencil[s].order;
      ops.n_rows = scratch.parts[0][s].n_rows;
      ops.row = scratch.parts[0][s].row;
      ops.coincident_ignored = 0;
      ops.normal_equation_fits = ops.qr_fits = 0;
      std::size_t len = 0;
      for (int u = 0; u < thread_count(); ++u) {
        ops.coincident_ignored += scratch.parts[u][s].coincident_ignored;
        ops.normal_equation_fits += scratch.parts[u][s].normal_equation_fits;
        ops.qr_fits += scratch.parts[u][s].qr_fits;
        len += scratch.parts[u][s].neighbors.size();
      }
      ops.offsets.resize(n + 1);
      ops.neighbors.clear();  // no stale contents to move if the buffers must grow
      ops.weights.clear();
      ops.neighbors.resize(len);
      ops.weights.resize(len * static_cast<std::size_t>(ops.n_rows));
      ops.order_used.resize(n);
    }
    // Implicit barrier after single: every thread copies its part into place.
    for (std::size_t s = 0; s < sets.size(); ++s) {
      auto& ops = sets[s];
      const auto& part = scratch.parts[t][s];
      Index base = 0;
      for (int u = 0; u < t; ++u) base += static_cast<Index>(scratch.parts[u][s].neighbors.size());
      for (std::size_t q = 0; q < last - first; ++q) ops.offsets[first + q + 1] = base + part.offsets[q + 1];
      std::copy(part.neighbors.begin(), part.neighbors.end(), ops.neighbors.begin() + base);
      std::copy(part.weights.begin(), part.weights.end(),
                ops.weights.begin() + static_cast<std::size_t>(base) * ops.n_rows);
      std::copy(part.order_used.begin(), part.order_used.end(), ops.order_used.begin() + first);
    }
  }
  for (auto& ops : sets) ops.offsets[0] = 0;
}

template <int D>
std::vector<WlsOperators<D>> build_operator_sets(std::span<const Vec<D>> positions, const NeighborList& neighbors,
                                                 const Box<D>& box, const WlsOptions& options,
                                                 std::span<const Stencil> stencils) {
  return build_operator_sets(positions, neighbors, box, options, stencils, 0, neighbors.size());
}

template <int D>
WlsOperators<D> build_operators(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                                const WlsOptions& options, std::size_t first, std::size_t last) {
  return std::move(build_operator_sets(positions, neighbors, box, options, std::span<const Stencil>(&options.stencil, 1),
                                       first, last)
                       .front());
}

std::vector<Stencil> one_sided_stencils(int dim, StencilKind kind) {
  std::vector<Stencil> out;
  for (int a = 0; a < dim; ++a)
    for (const int side : {1, -1}) out.push_back({kind, a, side});
  return out;
}

template <int D>
WlsOperators<D> build_operators(std::span<const Vec<D>> positions, const NeighborList& neighbors, const Box<D>& box,
                                const WlsOptions& options) {
  return build_operators(positions, neighbors, box, options, 0, neighbors.size());
}

template <int D>
void append_rows(WlsOperators<D>& into, const WlsOperators<D>& rows) {
  if (into.n_rows != rows.n_rows || into.row != rows.row) throw std::invalid_argument("append_rows: operator sets differ in rows");
  const Index base = into.offsets.back();
  for (std::size_t k = 1; k < rows.offsets.size(); ++k) into.offsets.push_back(base + rows.offsets[k]);
  into.neighbors.insert(into.neighbors.end(), rows.neighbors.begin(), rows.neighbors.end());
  into.weights.insert(into.weights.end(), rows.weights.begin(), rows.weights.end());
  into.order_used.insert(into.order_used.end(), rows.order_used.begin(), rows.order_used.end());
  into.coincident_ignored += rows.coincident_ignored;
  into.normal_equation_fits += rows.normal_equation_fits;
  into.qr_fits += rows.qr_fits;
}

template <int D>
std::array<std::size_t, 5> count_orders(const WlsOperators<D>& ops) {
  std::array<std::size_t, 5> counts{};
  for (const auto p : ops.order_used) ++counts[static_cast<std::size_t>(p)];
  return counts;
}

template <int D>
void apply(const WlsOperators<D>& ops, Derivative which, std::span<const double> f, std::span<double> out) {
  const int row = ops.row[static_cast<int>(which)];
  if (row < 0 || row >= ops.n_rows) throw std::invalid_argument("apply: derivative not built in these operators");
  if (out.size() != ops.size()) throw std::invalid_argument("apply: output size differs from the number of queries");
  for (std::size_t i = 0; i < ops.size(); ++i) out[i] = apply(ops, which, i, f);
}

template <int D>
void apply_all(const WlsOperators<D>& ops, std::span<const double> f, std::span<double> out) {
  const std::size_t n_rows = static_cast<std::size_t>(ops.n_rows);
  if (out.size() != ops.size() * n_rows) throw std::invalid_argument("apply_all: output size must be queries x rows");
  for (std::size_t i = 0; i < ops.size(); ++i) apply_all(ops, i, f, out.subspan(i * n_rows, n_rows));
}

#define LPM_WLS_OPERATORS_INSTANTIATE(D)                                                                   \
  template WlsOperators<D> build_operators<D>(std::span<const Vec<D>>, const NeighborList&, const Box<D>&, \
                                              const WlsOptions&, std::size_t, std::size_t);                \
  template WlsOperators<D> build_operators<D>(std::span<const Vec<D>>, const NeighborList&, const Box<D>&, \
                                              const WlsOptions&);                                          \
  template std::vector<WlsOperators<D>> build_operator_sets<D>(std::span<const Vec<D>>, const NeighborList&,       \
                                                               const Box<D>&, const WlsOptions&,                  \
                                                               std::span<const Stencil>, std::size_t, std::size_t); \
  template std::vector<WlsOperators<D>> build_operator_sets<D>(std::span<const Vec<D>>, const NeighborList&,       \
                                                               const Box<D>&, const WlsOptions&,                  \
                                                               std::span<const Stencil>);                         \
  template void build_operator_sets<D>(std::span<const Vec<D>>, const NeighborList&, const Box<D>&,             \
                                       const WlsOptions&, std::span<const Stencil>, std::vector<WlsOperators<D>>&, \
                                       OperatorBuildScratch<D>&);                                                  \
  template void build_operator_sets<D>(std::span<const Vec<D>>, const NeighborList&, const Box<D>&,             \
                                       std::span<const WlsOptions>, std::vector<WlsOperators<D>>&,              \
                                       OperatorBuildScratch<D>&);                                                  \
  template std::int64_t refit_operator_sets<D>(std::span<const Vec<D>>, const Box<D>&, std::span<const WlsOptions>, \
                                               std::vector<WlsOperators<D>>&, OperatorBuildScratch<D>&);      \
  template void append_rows<D>(WlsOperators<D>&, const WlsOperators<D>&);                                  \
  template std::array<std::size_t, 5> count_orders<D>(const WlsOperators<D>&);                             \
  template void apply<D>(const WlsOperators<D>&, Derivative, std::span<const double>, std::span<double>); \
  template void apply_all<D>(const WlsOperators<D>&, std::span<const double>, std::span<double>);

LPM_WLS_OPERATORS_INSTANTIATE(1)
LPM_WLS_OPERATORS_INSTANTIATE(2)
LPM_WLS_OPERATORS_INSTANTIATE(3)

}  // namespace lpm
