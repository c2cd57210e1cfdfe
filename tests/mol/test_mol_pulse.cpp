// The MOL semi-discretisation on the paper's Gaussian pulse (rho 0.01, P = 5 + 2 exp(-100 x^2),
// u = 0, periodic [-1.5, 1.5], gamma 5/3): spatial orders at t = 0.01 (smooth), and the
// limiter at t = 0.04 (shocks). Fixed-step RK loops (MolTestSupport.hpp) at CFL 0.4; the time
// integrator's order is at least the spatial order (SSP-RK3 for orders 1-2, RK4 for 3-4), so
// at fixed CFL its error falls at least as fast as the spatial one and cannot fake an order.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "MolTestSupport.hpp"
#include "reference/GridSolver.hpp"

using namespace lpm;

namespace {

constexpr double kGamma = 5.0 / 3.0;
constexpr double kLo = -1.5, kHi = 1.5;
const double kMaxSound = std::sqrt(kGamma * 7.0 * 100.0);  // c at the pulse's peak (P 7, V 100)

double initial_pressure(double x) { return 5.0 + 2.0 * std::exp(-100.0 * x * x); }

// N particles at the nodes lo + i dx, so that the particles of N are every k-th of k N.
Particles<1> pulse_particles(int n) {
  Particles<1> p;
  const double dx = (kHi - kLo) / n;
  for (int i = 0; i < n; ++i) {
    Vec<1> x;
    x[0] = kLo + i * dx;
    p.push_back(x, Vec<1>::Zero(), 100.0, initial_pressure(x[0]), 0.01 * dx, i, 0);
  }
  return p;
}

struct Run {
  Particles<1> particles;
  FormCounters counters;
};

Run run_pulse(int order, bool limited, int n, double t_end, double cfl = 0.4) {
  Box<1> box;
  box.lo[0] = kLo;
  box.hi[0] = kHi;
  box.periodic[0] = true;
  BoundaryKinds<1> kinds{};
  kinds[0] = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  MolOptions o;
  o.spatial_order = order;
  o.limited = limited;
  Run r{pulse_particles(n), {}};
  SemiDiscretisation<1> sd(box, kinds, {Polytropic{kGamma}}, r.particles, o);
  std::vector<double> y(sd.state_size());
  sd.pack(r.particles, y);
  const double dt = cfl * (kHi - kLo) / n / kMaxSound;
  test::integrate(sd, y, t_end, dt, order >= 3 ? test::Rk::classic4 : test::Rk::ssp3);
  sd.unpack(y, r.particles);
  r.counters = sd.counters();
  return r;
}

GridSolution grid(int cells, double t_end) {
  GridSolverOptions o;
  o.cells = cells;
  o.x_lo = kLo;
  o.x_hi = kHi;
  o.left = o.right = GridSolverOptions::Boundary::Periodic;
  return solve_on_grid(o, RiemannMaterial{kGamma, 0.0},
                       [](double x) { return PrimitiveState{0.01, 0.0, initial_pressure(x)}; }, t_end);
}

// L1 (volume mean) of P at the particles against a grid solution.
double l1_against_grid(const Particles<1>& p, const GridSolution& ref) {
  double e = 0.0, w = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += p.m[i] * p.V[i] * std::abs(p.P[i] - interpolate(ref, p.x[i][0]).p);
    w += p.m[i] * p.V[i];
  }
  return e / w;
}

// L1 of P of the grid solver itself with the cells of `coarse`.
double grid_l1(const GridSolution& coarse, const GridSolution& ref) {
  double e = 0.0;
  for (std::size_t j = 0; j < coarse.x.size(); ++j) e += std::abs(coarse.p[j] - interpolate(ref, coarse.x[j]).p);
  return e / static_cast<double>(coarse.x.size());
}

// L1 of P along particle paths against a finer particle run: particle i of `p` and particle
// k i of `fine` (k = fine / coarse count) carry the same mass coordinate.
double l1_against_fine(const Particles<1>& p, const Particles<1>& fine) {
  const std::size_t k = fine.size() / p.size();
  double e = 0.0, w = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += p.m[i] * p.V[i] * std::abs(p.P[i] - fine.P[k * i]);
    w += p.m[i] * p.V[i];
  }
  return e / w;
}

std::vector<double> orders(const std::vector<double>& err) {
  std::vector<double> q;
  for (std::size_t k = 1; k < err.size(); ++k) q.push_back(std::log2(err[k - 1] / err[k]));
  return q;
}

// Total variation of P over the particles in the order of their positions (periodic).
double total_variation(const Particles<1>& p) {
  std::vector<std::pair<double, double>> xp;
  for (std::size_t i = 0; i < p.size(); ++i) xp.emplace_back(p.x[i][0], p.P[i]);
  std::sort(xp.begin(), xp.end());
  double tv = 0.0;
  for (std::size_t i = 0; i < xp.size(); ++i) tv += std::abs(xp[(i + 1) % xp.size()].second - xp[i].second);
  return tv;
}

}  // namespace

TEST_CASE("MOL pulse at t = 0.01: orders 2 and 3 from N = 300 to 600", "[mol][pulse]") {
  // The 9600-cell grid reference has L1 ~ 1e-6 (second order, 4.3e-4 at 1200 cells), below a
  // fiftieth of the errors compared here (order 2: 5.2e-3, 1.4e-3; order 3: 4.1e-4, 5.5e-5).
  const GridSolution ref = grid(9600, 0.01);
  const double e2_300 = l1_against_grid(run_pulse(2, false, 300, 0.01).particles, ref);
  const double e2_600 = l1_against_grid(run_pulse(2, false, 600, 0.01).particles, ref);
  const double e3_300 = l1_against_grid(run_pulse(3, false, 300, 0.01).particles, ref);
  const double e3_600 = l1_against_grid(run_pulse(3, false, 600, 0.01).particles, ref);
  INFO("order 2: " << e2_300 << " " << e2_600 << "; order 3: " << e3_300 << " " << e3_600);
  CHECK(std::log2(e2_300 / e2_600) >= 1.9);  // measured 1.94
  CHECK(std::log2(e3_300 / e3_600) >= 2.8);  // measured 2.88
}

TEST_CASE("MOL pulse at t = 0.01: the full ladder N = 300 ... 2400, unlimited and limited", "[mol][pulse][slow]") {
  // Orders 1, 2 against the 9600-cell grid reference (L1 ~ 1e-6, below a tenth of every error
  // compared). Orders 3, 4 reach 1e-6 ... 1e-8 at N = 2400, below what a second-order grid
  // code can resolve at any affordable size, so they are compared along particle paths with an
  // order-4 run at N = 4800 (same mass coordinates; its error is about 1/16 of the order-4 error
  // at 2400, which can raise the last measured order-4 value by at most log2(16/15) = 0.09).
  const GridSolution ref = grid(9600, 0.01);
  const Particles<1> fine = run_pulse(4, false, 4800, 0.01, 0.8).particles;
  const std::vector<int> ns{300, 600, 1200, 2400};
  struct Row {
    int order;
    bool limited;
    std::vector<double> min_order;
  };
  // Order 1 is pre-asymptotic here (measured 0.82, 0.89, 0.94): the first two pairs are held to
  // 0.8, the last to the asymptotic 0.9. Limited variants: at most 0.2 below the unlimited bound.
  const std::vector<Row> rows{{1, false, {0.8, 0.8, 0.9}},  {2, false, {1.9, 1.9, 1.9}}, {3, false, {2.8, 2.8, 2.8}},
                              {4, false, {3.6, 3.6, 3.6}},  {2, true, {1.7, 1.7, 1.7}},  {3, true, {2.6, 2.6, 2.6}},
                              {4, true, {3.4, 3.4, 3.4}}};
  for (const Row& row : rows) {
    std::vector<double> err;
    for (int n : ns) {
      const Run r = run_pulse(row.order, row.limited, n, 0.01);
      err.push_back(row.order <= 2 ? l1_against_grid(r.particles, ref) : l1_against_fine(r.particles, fine));
      CHECK(r.counters.invalid_returns == 0);
      CHECK(r.counters.list_builds * 20 < r.counters.rhs_calls);
    }
    const std::vector<double> q = orders(err);
    for (std::size_t k = 0; k < q.size(); ++k) {
      INFO("order " << row.order << (row.limited ? " limited" : "") << ": L1 " << err[k] << " -> " << err[k + 1]
                    << " (N = " << ns[k] << " -> " << ns[k + 1] << "), measured order " << q[k]);
      CHECK(q[k] >= row.min_order[k]);
    }
  }
  // At equal unknowns, order 3 beats the second-order grid solver (PLM, HLLC, RK3) by 10x.
  const double lp3 = l1_against_grid(run_pulse(3, false, 1200, 0.01).particles, ref);
  const double grid1200 = grid_l1(grid(1200, 0.01), ref);
  INFO("order 3 at N = 1200: " << lp3 << ", grid solver with 1200 cells: " << grid1200);
  CHECK(lp3 <= 0.1 * grid1200);
}

TEST_CASE("MOL pulse with shocks (t = 0.04): the limiter removes the oscillations", "[mol][pulse][slow]") {
  // No oscillations: the total variation of P may exceed the reference's by at most 1 % of the
  // pulse's jump (2.0). The unlimited variants exceed it by 0.8 - 2 (new extrema behind the
  // shocks); the limited ones measured 0.03 - 0.12 below it.
  const GridSolution ref = grid(9600, 0.04);
  double tv_ref = 0.0;
  for (std::size_t j = 0; j < ref.p.size(); ++j) tv_ref += std::abs(ref.p[(j + 1) % ref.p.size()] - ref.p[j]);
  const double grid1200 = grid_l1(grid(1200, 0.04), ref);
  for (int order : {2, 3, 4}) {
    const Run r = run_pulse(order, true, 1200, 0.04);
    const double tv = total_variation(r.particles);
    const double l1 = l1_against_grid(r.particles, ref);
    INFO("order " << order << " limited: TV " << tv << " (reference " << tv_ref << "), L1 " << l1
                  << " (grid solver 1200 cells: " << grid1200 << ")");
    CHECK(tv <= tv_ref + 0.02);
    CHECK(r.counters.invalid_returns == 0);
  }
  // The check can fail: without the limiter the order-3 run oscillates.
  const double tv3 = total_variation(run_pulse(3, false, 1200, 0.04).particles);
  INFO("order 3 unlimited: TV " << tv3);
  CHECK(tv3 > tv_ref + 0.2);
}
