#include "reference/ExactRiemann.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lpm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRelTol = 1e-12;
constexpr int kMaxIterations = 200;

// Velocity change across the wave of one side as a function of the star pressure (Toro 4.6-4.7
// with P -> P + Pinf), and its derivative.
struct WaveCurve {
  PrimitiveState s;
  RiemannMaterial m;
  double c;

  double pbar(double p) const { return p + m.Pinf; }

  double f(double p) const {
    const double g = m.gamma;
    if (p > s.p) {
      const double A = 2.0 / ((g + 1.0) * s.rho);
      const double B = (g - 1.0) / (g + 1.0) * pbar(s.p);
      return (p - s.p) * std::sqrt(A / (pbar(p) + B));
    }
    return 2.0 * c / (g - 1.0) * (std::pow(pbar(p) / pbar(s.p), (g - 1.0) / (2.0 * g)) - 1.0);
  }

  double df(double p) const {
    const double g = m.gamma;
    if (p > s.p) {
      const double A = 2.0 / ((g + 1.0) * s.rho);
      const double B = (g - 1.0) / (g + 1.0) * pbar(s.p);
      const double q = std::sqrt(A / (pbar(p) + B));
      return q * (1.0 - 0.5 * (p - s.p) / (pbar(p) + B));
    }
    return std::pow(pbar(p) / pbar(s.p), -(g + 1.0) / (2.0 * g)) / (s.rho * c);
  }

  double star_density(double p) const {
    const double g = m.gamma;
    const double ratio = pbar(p) / pbar(s.p);
    if (p > s.p) {
      const double G = (g - 1.0) / (g + 1.0);
      return s.rho * (ratio + G) / (G * ratio + 1.0);
    }
    return s.rho * std::pow(ratio, 1.0 / g);
  }
};

bool is_vacuum(const PrimitiveState& s) { return s.rho == 0.0; }

void check_side(const PrimitiveState& s, const RiemannMaterial& m, const char* side) {
  if (!(m.gamma > 1.0) || !std::isfinite(m.Pinf))
    throw std::invalid_argument(std::string("solve_riemann: invalid material on the ") + side);
  if (is_vacuum(s)) return;
  if (!(s.rho > 0.0) || !std::isfinite(s.rho) || !std::isfinite(s.u) || !std::isfinite(s.p) || !(s.p > -m.Pinf))
    throw std::invalid_argument(std::string("solve_riemann: invalid state on the ") + side);
}

// Toro's adaptive guess (PVRS / TRRS / TSRS, section 9.5.1) in terms of P + Pinf when both sides
// share gamma and Pinf; otherwise the PVRS value. The iteration is safeguarded, so the guess
// only needs to be inside the admissible range.
double initial_guess(const WaveCurve& L, const WaveCurve& R) {
  const double du = R.s.u - L.s.u;
  const double p_pv = 0.5 * (L.s.p + R.s.p) - 0.125 * du * (L.s.rho + R.s.rho) * (L.c + R.c);
  double guess = p_pv;
  if (L.m.gamma == R.m.gamma && L.m.Pinf == R.m.Pinf) {
    const double g = L.m.gamma, Pinf = L.m.Pinf;
    const double bl = L.pbar(L.s.p), br = R.pbar(R.s.p);
    const double bmin = std::min(bl, br), bmax = std::max(bl, br);
    const double b_pv = std::max(0.0, p_pv + Pinf);
    if (bmax / bmin < 2.0 && bmin <= b_pv && b_pv <= bmax) {
      guess = p_pv;
    } else if (b_pv < bmin) {
      const double z = (g - 1.0) / (2.0 * g);
      const double num = L.c + R.c - 0.5 * (g - 1.0) * du;
      guess = std::pow(num / (L.c / std::pow(bl, z) + R.c / std::pow(br, z)), 1.0 / z) - Pinf;
    } else {
      const double gl = std::sqrt(2.0 / ((g + 1.0) * L.s.rho) / (b_pv + (g - 1.0) / (g + 1.0) * bl));
      const double gr = std::sqrt(2.0 / ((g + 1.0) * R.s.rho) / (b_pv + (g - 1.0) / (g + 1.0) * br));
      guess = (gl * bl + gr * br - du) / (gl + gr) - Pinf;
    }
  }
  return guess;
}

// Root of g(p) = f_L(p) + f_R(p) + du on (p_floor, inf), given g(p_floor) < 0. g is increasing
// and concave, so Newton converges from most guesses; a bracket keeps every iterate admissible
// and bisection takes over whenever a Newton step leaves it.
double solve_star_pressure(const WaveCurve& L, const WaveCurve& R, double p_floor, int& iterations) {
  const double du = R.s.u - L.s.u;
  auto g = [&](double p) { return L.f(p) + R.f(p) + du; };

  double lo = p_floor;
  double hi = std::max({L.s.p, R.s.p, p_floor + 1.0});
  while (g(hi) <= 0.0) hi = p_floor + 2.0 * (hi - p_floor);

  double p = initial_guess(L, R);
  if (!(p > lo && p < hi)) p = 0.5 * (lo + hi);

  for (iterations = 1; iterations <= kMaxIterations; ++iterations) {
    const double gp = g(p);
    if (gp == 0.0) return p;
    (gp < 0.0 ? lo : hi) = p;
    double next = p - gp / (L.df(p) + R.df(p));
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::abs(next - p) <= kRelTol * (next - p_floor);
    p = next;
    if (converged) return p;
  }
  throw std::runtime_error("solve_riemann: star pressure iteration did not converge");
}

// Speed of a left-facing shock into state s that raises the pressure to p_star (Toro 4.52).
double left_shock_speed_into(const PrimitiveState& s, const RiemannMaterial& m, double p_star) {
  const double g = m.gamma;
  const double ratio = (p_star + m.Pinf) / (s.p + m.Pinf);
  return s.u - sound_speed(m, s) * std::sqrt((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g));
}

// State for xi <= u_star inside the left wave fan, shock or star region. The right side is
// handled by mirroring (u -> -u, xi -> -xi).
PrimitiveState sample_left_side(const PrimitiveState& s, const RiemannMaterial& m, RiemannWave wave, double p_star,
                                double u_star, double rho_star, double xi) {
  const double g = m.gamma;
  const double c = sound_speed(m, s);
  const PrimitiveState star{rho_star, u_star, p_star};
  const double ratio = (p_star + m.Pinf) / (s.p + m.Pinf);
  if (wave == RiemannWave::Shock) return xi < left_shock_speed_into(s, m, p_star) ? s : star;
  const double head = s.u - c;
  const double tail = u_star - c * std::pow(ratio, (g - 1.0) / (2.0 * g));
  if (xi <= head) return s;
  if (xi >= tail) return star;
  const double fac = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * c) * (s.u - xi);
  return {s.rho * std::pow(fac, 2.0 / (g - 1.0)), 2.0 / (g + 1.0) * (c + 0.5 * (g - 1.0) * s.u + xi),
          (s.p + m.Pinf) * std::pow(fac, 2.0 * g / (g - 1.0)) - m.Pinf};
}

PrimitiveState mirrored(PrimitiveState s) { return {s.rho, -s.u, s.p}; }

}  // namespace

ExactRiemannSolution solve_riemann(PrimitiveState L, PrimitiveState R, RiemannMaterial mL, RiemannMaterial mR) {
  check_side(L, mL, "left");
  check_side(R, mR, "right");
  if (is_vacuum(L) && is_vacuum(R)) throw std::invalid_argument("solve_riemann: vacuum on both sides");

  ExactRiemannSolution sol;
  sol.left = L;
  sol.right = R;
  sol.left_material = mL;
  sol.right_material = mR;

  if (is_vacuum(R)) {
    sol.kind = ExactRiemannSolution::Kind::RightVacuum;
    sol.left_wave = RiemannWave::Rarefaction;
    sol.p_star = -mL.Pinf;
    sol.u_star = kNaN;
    sol.u_star_left = L.u + 2.0 * sound_speed(mL, L) / (mL.gamma - 1.0);
    sol.u_star_right = kInf;
    return sol;
  }
  if (is_vacuum(L)) {
    sol.kind = ExactRiemannSolution::Kind::LeftVacuum;
    sol.right_wave = RiemannWave::Rarefaction;
    sol.p_star = -mR.Pinf;
    sol.u_star = kNaN;
    sol.u_star_left = -kInf;
    sol.u_star_right = R.u - 2.0 * sound_speed(mR, R) / (mR.gamma - 1.0);
    return sol;
  }

  const WaveCurve wl{L, mL, sound_speed(mL, L)};
  const WaveCurve wr{R, mR, sound_speed(mR, R)};
  const double p_floor = std::max(-mL.Pinf, -mR.Pinf);
  const bool cavitation = wl.f(p_floor) + wr.f(p_floor) + (R.u - L.u) >= 0.0;

  const double p = cavitation ? p_floor : solve_star_pressure(wl, wr, p_floor, sol.iterations);
  sol.kind = cavitation ? ExactRiemannSolution::Kind::Cavitation : ExactRiemannSolution::Kind::Regular;
  sol.p_star = p;
  sol.left_wave = p > L.p ? RiemannWave::Shock : RiemannWave::Rarefaction;
  sol.right_wave = p > R.p ? RiemannWave::Shock : RiemannWave::Rarefaction;
  sol.rho_star_left = wl.star_density(p);
  sol.rho_star_right = wr.star_density(p);
  sol.u_star_left = L.u - wl.f(p);
  sol.u_star_right = R.u + wr.f(p);
  if (cavitation) {
    sol.u_star = kNaN;
  } else {
    // The two one-sided values agree to the iteration tolerance; their average is the best estimate.
    sol.u_star = 0.5 * (sol.u_star_left + sol.u_star_right);
    sol.u_star_left = sol.u_star_right = sol.u_star;
  }
  return sol;
}

PrimitiveState ExactRiemannSolution::sample(double xi) const {
  if (xi <= u_star_left)
    return sample_left_side(left, left_material, left_wave, p_star, u_star_left, rho_star_left, xi);
  if (xi >= u_star_right) {
    const PrimitiveState m = sample_left_side(mirrored(right), right_material, right_wave, p_star, -u_star_right,
                                              rho_star_right, -xi);
    return mirrored(m);
  }
  return {0.0, xi, p_star};
}

PrimitiveState ExactRiemannSolution::sample(double x, double t, double x0) const {
  if (t <= 0.0) return x <= x0 ? left : right;
  return sample((x - x0) / t);
}

double ExactRiemannSolution::left_shock_speed() const {
  return left_wave == RiemannWave::Shock ? left_shock_speed_into(left, left_material, p_star) : kNaN;
}

double ExactRiemannSolution::right_shock_speed() const {
  return right_wave == RiemannWave::Shock ? -left_shock_speed_into(mirrored(right), right_material, p_star) : kNaN;
}

}  // namespace lpm
