#include "reference/GridSolver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace lpm {
namespace {

using Boundary = GridSolverOptions::Boundary;
using Flux = std::array<double, 3>;

enum class Limiter { MC, Minmod, VanLeer };

Limiter parse_limiter(const std::string& name) {
  if (name == "mc") return Limiter::MC;
  if (name == "minmod") return Limiter::Minmod;
  if (name == "van_leer") return Limiter::VanLeer;
  throw std::invalid_argument("solve_on_grid: unknown limiter '" + name + "' (mc, minmod, van_leer)");
}

double limited_slope(Limiter limiter, double dl, double dr) {
  if (dl * dr <= 0.0) return 0.0;
  switch (limiter) {
    case Limiter::Minmod:
      return std::abs(dl) < std::abs(dr) ? dl : dr;
    case Limiter::VanLeer:
      return 2.0 * dl * dr / (dl + dr);
    case Limiter::MC:
      break;
  }
  return std::copysign(std::min({2.0 * std::abs(dl), 2.0 * std::abs(dr), 0.5 * std::abs(dl + dr)}), dl);
}

struct Gas {
  double gamma, Pinf;

  double energy(const PrimitiveState& w) const {
    return (w.p + gamma * Pinf) / (gamma - 1.0) + 0.5 * w.rho * w.u * w.u;
  }
  double pressure(double rho, double mom, double E) const {
    return (gamma - 1.0) * (E - 0.5 * mom * mom / rho) - gamma * Pinf;
  }
  double sound(const PrimitiveState& w) const { return std::sqrt(gamma * (w.p + Pinf) / w.rho); }
  bool valid(const PrimitiveState& w) const { return w.rho > 0.0 && w.p > -Pinf && std::isfinite(w.p); }

  Flux physical_flux(const PrimitiveState& w, double E) const {
    return {w.rho * w.u, w.rho * w.u * w.u + w.p, (E + w.p) * w.u};
  }

  // HLLC (Toro section 10.4) with Davis wave-speed estimates; only E(P, rho, u) is EOS-specific.
  Flux hllc(const PrimitiveState& L, const PrimitiveState& R) const {
    const double cL = sound(L), cR = sound(R);
    const double SL = std::min(L.u - cL, R.u - cR);
    const double SR = std::max(L.u + cL, R.u + cR);
    const double EL = energy(L), ER = energy(R);
    if (SL >= 0.0) return physical_flux(L, EL);
    if (SR <= 0.0) return physical_flux(R, ER);
    const double mL = L.rho * (SL - L.u), mR = R.rho * (SR - R.u);
    const double Ss = (R.p - L.p + L.u * mL - R.u * mR) / (mL - mR);
    const bool left = Ss >= 0.0;
    const PrimitiveState& K = left ? L : R;
    const double S = left ? SL : SR, E = left ? EL : ER;
    const double fac = K.rho * (S - K.u) / (S - Ss);
    const Flux FK = physical_flux(K, E);
    const Flux UK{K.rho, K.rho * K.u, E};
    const Flux Us{fac, fac * Ss, fac * (E / K.rho + (Ss - K.u) * (Ss + K.p / (K.rho * (S - K.u))))};
    return {FK[0] + S * (Us[0] - UK[0]), FK[1] + S * (Us[1] - UK[1]), FK[2] + S * (Us[2] - UK[2])};
  }
};

struct ConservedField {
  std::vector<double> rho, mom, E;
  explicit ConservedField(std::size_t n) : rho(n), mom(n), E(n) {}
};

class Solver {
 public:
  Solver(const GridSolverOptions& o, const RiemannMaterial& m)
      : opt_(o),
        gas_{m.gamma, m.Pinf},
        limiter_(parse_limiter(o.limiter)),
        n_(o.cells),
        h_((o.x_hi - o.x_lo) / o.cells),
        w_(n_ + 2 * kGhost),
        slope_(n_ + 2 * kGhost),
        flux_(n_ + 1),
        area_(n_ + 1),
        volume_(n_) {
    const int a = o.geometry_alpha;
    for (int f = 0; f <= n_; ++f) area_[f] = std::pow(face(f), a);
    for (int i = 0; i < n_; ++i)
      volume_[i] = a == 0 ? h_ : (std::pow(face(i + 1), a + 1) - std::pow(face(i), a + 1)) / (a + 1);
  }

  double face(int f) const { return opt_.x_lo + f * h_; }
  double centre(int i) const { return opt_.x_lo + (i + 0.5) * h_; }

  ConservedField initial_averages(const std::function<PrimitiveState(double)>& initial) const {
    static constexpr std::array<double, 3> node{-0.7745966692414834, 0.0, 0.7745966692414834};
    static constexpr std::array<double, 3> weight{5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    ConservedField U(n_);
    for (int i = 0; i < n_; ++i) {
      double wsum = 0.0, r = 0.0, m = 0.0, E = 0.0;
      for (int q = 0; q < 3; ++q) {
        const double x = centre(i) + 0.5 * h_ * node[q];
        const double w = weight[q] * std::pow(x, opt_.geometry_alpha);
        const PrimitiveState s = initial(x);
        if (!gas_.valid(s)) throw std::invalid_argument("solve_on_grid: invalid initial state");
        wsum += w;
        r += w * s.rho;
        m += w * s.rho * s.u;
        E += w * gas_.energy(s);
      }
      U.rho[i] = r / wsum;
      U.mom[i] = m / wsum;
      U.E[i] = E / wsum;
    }
    return U;
  }

  PrimitiveState primitive(const ConservedField& U, int i) const {
    const PrimitiveState w{U.rho[i], U.mom[i] / U.rho[i], gas_.pressure(U.rho[i], U.mom[i], U.E[i])};
    if (!gas_.valid(w)) throw std::runtime_error("solve_on_grid: invalid state (rho <= 0 or P <= -Pinf)");
    return w;
  }

  double stable_dt(const ConservedField& U) const {
    double smax = 0.0;
    for (int i = 0; i < n_; ++i) {
      const PrimitiveState w = primitive(U, i);
      smax = std::max(smax, std::abs(w.u) + gas_.sound(w));
    }
    return opt_.cfl * h_ / smax;
  }

  // dU/dt of the semi-discretisation.
  void rate(const ConservedField& U, ConservedField& dU) {
    for (int i = 0; i < n_; ++i) w_[i + kGhost] = primitive(U, i);
    fill_ghosts();
    for (int j = 1; j + 1 < static_cast<int>(w_.size()); ++j) slope_[j] = cell_slope(j);
    for (int f = 0; f <= n_; ++f) {
      const int jl = f + kGhost - 1, jr = f + kGhost;
      flux_[f] = gas_.hllc(shifted(w_[jl], slope_[jl], 0.5), shifted(w_[jr], slope_[jr], -0.5));
    }
    for (int i = 0; i < n_; ++i) {
      const Flux& Fl = flux_[i];
      const Flux& Fr = flux_[i + 1];
      const double al = area_[i], ar = area_[i + 1], inv_v = 1.0 / volume_[i];
      dU.rho[i] = -(ar * Fr[0] - al * Fl[0]) * inv_v;
      dU.mom[i] = (-(ar * Fr[1] - al * Fl[1]) + (ar - al) * w_[i + kGhost].p) * inv_v;
      dU.E[i] = -(ar * Fr[2] - al * Fl[2]) * inv_v;
    }
  }

  int cells() const { return n_; }

 private:
  static constexpr int kGhost = 2;

  static PrimitiveState shifted(const PrimitiveState& w, const PrimitiveState& s, double f) {
    return {w.rho + f * s.rho, w.u + f * s.u, w.p + f * s.p};
  }

  PrimitiveState cell_slope(int j) const {
    const PrimitiveState& a = w_[j - 1];
    const PrimitiveState& b = w_[j];
    const PrimitiveState& c = w_[j + 1];
    const PrimitiveState s{limited_slope(limiter_, b.rho - a.rho, c.rho - b.rho),
                           limited_slope(limiter_, b.u - a.u, c.u - b.u), limited_slope(limiter_, b.p - a.p, c.p - b.p)};
    // Drop to first order where a face value would be unphysical (strong rarefactions).
    if (!gas_.valid(shifted(b, s, 0.5)) || !gas_.valid(shifted(b, s, -0.5))) return {0.0, 0.0, 0.0};
    return s;
  }

  void fill_ghosts() {
    const int g = kGhost;
    for (int k = 1; k <= g; ++k) {
      w_[g - k] = ghost(opt_.left, g, g - 1 + k, g + n_ - k);
      w_[g + n_ - 1 + k] = ghost(opt_.right, g + n_ - 1, g + n_ - k, g - 1 + k);
    }
  }

  // Ghost value: a copy of the boundary cell `edge` (zero gradient), the reflection of `mirror`,
  // or the periodic `image`.
  PrimitiveState ghost(Boundary b, int edge, int mirror, int image) const {
    switch (b) {
      case Boundary::Periodic:
        return w_[image];
      case Boundary::Reflective:
        return {w_[mirror].rho, -w_[mirror].u, w_[mirror].p};
      case Boundary::Transmissive:
        break;
    }
    return w_[edge];
  }

  GridSolverOptions opt_;
  Gas gas_;
  Limiter limiter_;
  int n_;
  double h_;
  std::vector<PrimitiveState> w_, slope_;
  std::vector<Flux> flux_;
  std::vector<double> area_, volume_;
};

void validate(const GridSolverOptions& o, const RiemannMaterial& m, double t_end) {
  if (o.cells < 2) throw std::invalid_argument("solve_on_grid: need at least 2 cells");
  if (!(o.x_hi > o.x_lo)) throw std::invalid_argument("solve_on_grid: empty interval");
  if (!(o.cfl > 0.0)) throw std::invalid_argument("solve_on_grid: cfl must be positive");
  if ((o.left == Boundary::Periodic) != (o.right == Boundary::Periodic))
    throw std::invalid_argument("solve_on_grid: periodic boundaries must be periodic on both sides");
  if (o.geometry_alpha < 0 || o.geometry_alpha > 2) throw std::invalid_argument("solve_on_grid: alpha must be 0, 1, 2");
  if (o.geometry_alpha > 0 && o.x_lo < 0.0) throw std::invalid_argument("solve_on_grid: radial geometry needs x_lo >= 0");
  if (o.geometry_alpha > 0 && o.left == Boundary::Periodic)
    throw std::invalid_argument("solve_on_grid: radial geometry cannot be periodic");
  if (!(m.gamma > 1.0)) throw std::invalid_argument("solve_on_grid: gamma must exceed 1");
  if (!(t_end >= 0.0)) throw std::invalid_argument("solve_on_grid: t_end must be >= 0");
}

// a U + b (V + dt dV), componentwise.
void combine(ConservedField& out, double a, const ConservedField& U, double b, const ConservedField& V,
             const ConservedField& dV, double dt) {
  for (std::size_t i = 0; i < out.rho.size(); ++i) {
    out.rho[i] = a * U.rho[i] + b * (V.rho[i] + dt * dV.rho[i]);
    out.mom[i] = a * U.mom[i] + b * (V.mom[i] + dt * dV.mom[i]);
    out.E[i] = a * U.E[i] + b * (V.E[i] + dt * dV.E[i]);
  }
}

}  // namespace

GridSolution solve_on_grid(const GridSolverOptions& options, const RiemannMaterial& material,
                           const std::function<PrimitiveState(double x)>& initial, double t_end) {
  validate(options, material, t_end);
  Solver solver(options, material);
  const std::size_t n = options.cells;
  ConservedField U = solver.initial_averages(initial);
  ConservedField U1(n), U2(n), dU(n);

  GridSolution out;
  double t = 0.0;
  while (t < t_end) {
    double dt = solver.stable_dt(U);
    // Stretch the step by up to 1e-9 rather than leave a round-off sized final step.
    const bool last = t + dt * (1.0 + 1e-9) >= t_end;
    if (last) dt = t_end - t;
    // SSP-RK3 (Shu-Osher form).
    solver.rate(U, dU);
    combine(U1, 0.0, U, 1.0, U, dU, dt);
    solver.rate(U1, dU);
    combine(U2, 0.75, U, 0.25, U1, dU, dt);
    solver.rate(U2, dU);
    combine(U, 1.0 / 3.0, U, 2.0 / 3.0, U2, dU, dt);
    t = last ? t_end : t + dt;
    ++out.steps;
  }

  out.time = t;
  out.x_lo = options.x_lo;
  out.x_hi = options.x_hi;
  out.periodic = options.left == Boundary::Periodic;
  out.x.resize(n);
  out.rho.resize(n);
  out.u.resize(n);
  out.p.resize(n);
  for (int i = 0; i < solver.cells(); ++i) {
    const PrimitiveState w = solver.primitive(U, i);
    out.x[i] = solver.centre(i);
    out.rho[i] = w.rho;
    out.u[i] = w.u;
    out.p[i] = w.p;
  }
  return out;
}

PrimitiveState interpolate(const GridSolution& s, double x) {
  const int n = static_cast<int>(s.x.size());
  if (n == 0) throw std::invalid_argument("interpolate: empty solution");
  const double h = (s.x_hi - s.x_lo) / n;
  const double q = (x - s.x_lo) / h - 0.5;
  auto at = [&](int i) { return PrimitiveState{s.rho[i], s.u[i], s.p[i]}; };
  int i = static_cast<int>(std::floor(q));
  const double f = q - i;
  int j = i + 1;
  if (s.periodic) {
    i = ((i % n) + n) % n;
    j = ((j % n) + n) % n;
  } else {
    if (q <= 0.0) return at(0);
    if (q >= n - 1) return at(n - 1);
  }
  const PrimitiveState a = at(i), b = at(j);
  return {a.rho + f * (b.rho - a.rho), a.u + f * (b.u - a.u), a.p + f * (b.p - a.p)};
}

}  // namespace lpm
