#include "reference/Sedov.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lpm {
namespace {

using Profile = std::array<double, 3>;  // f, g, h

// d(f, g, h)/d(ln xi) = xi d(f, g, h)/d xi.
Profile rates(double gamma, int nu, double eta, const Profile& y) {
  const double xi = std::exp(eta), delta = 2.0 / (nu + 2.0);
  const auto [f, g, h] = y;
  const double a = f - xi, c2 = gamma * h / g, k = (delta - 1.0) / delta;
  const double df = (-k * f * a + c2 * (nu - 1) * f / xi + 2.0 * k * h / g) / (a * a - c2);
  const double dg = -g * (df + (nu - 1) * f / xi) / a;
  const double dh = h * (gamma * dg / g - 2.0 * k / a);
  return {xi * df, xi * dg, xi * dh};
}

}  // namespace

SedovSolution::SedovSolution(double gamma, int dimension, double energy, double density, double ambient_pressure)
    : gamma_(gamma), energy_(energy), density_(density), ambient_(ambient_pressure), nu_(dimension) {
  if (!(gamma > 1.0) || dimension < 1 || dimension > 3 || !(energy > 0.0) || !(density > 0.0))
    throw std::invalid_argument("SedovSolution: need gamma > 1, dimension 1..3, energy > 0, density > 0");
  // 2e4 RK4 steps over ln xi in [ln 1e-6, 0]: xi0 is converged to 1e-10 (a tenth of the steps
  // changes it by < 1e-9).
  const int steps = 20000;
  const double eta_min = std::log(1e-6), d = eta_min / steps;
  Profile y{2.0 / (gamma + 1.0), (gamma + 1.0) / (gamma - 1.0), 2.0 / (gamma + 1.0)};
  auto axpy = [](const Profile& a, double s, const Profile& b) {
    return Profile{a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
  };
  const double sigma = nu_ == 1 ? 2.0 : nu_ == 2 ? 2.0 * std::numbers::pi : 4.0 * std::numbers::pi;
  auto energy_density = [&](double eta, const Profile& p) {
    // (g f^2/2 + h/(gamma-1)) xi^(nu-1) dxi = (...) xi^nu d eta
    return (0.5 * p[1] * p[0] * p[0] + p[2] / (gamma - 1.0)) * std::exp(nu_ * eta);
  };
  double integral = 0.0;
  for (int s = 0; s <= steps; ++s) {
    const double eta = s * d;
    eta_.push_back(eta);
    f_.push_back(y[0]);
    g_.push_back(y[1]);
    h_.push_back(y[2]);
    if (!std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); }))
      throw std::runtime_error("SedovSolution: the self-similar ODEs broke down (no regular solution for this gamma)");
    if (s == steps) break;
    const Profile k1 = rates(gamma, nu_, eta, y);
    const Profile k2 = rates(gamma, nu_, eta + 0.5 * d, axpy(y, 0.5 * d, k1));
    const Profile k3 = rates(gamma, nu_, eta + 0.5 * d, axpy(y, 0.5 * d, k2));
    const Profile k4 = rates(gamma, nu_, eta + d, axpy(y, d, k3));
    const Profile next{y[0] + d / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                       y[1] + d / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                       y[2] + d / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])};
    integral += 0.5 * (energy_density(eta, y) + energy_density(eta + d, next)) * (-d);
    y = next;
  }
  const double delta = 2.0 / (nu_ + 2.0);
  xi0_ = std::pow(delta * delta * sigma * integral, -1.0 / (nu_ + 2.0));
}

double SedovSolution::shock_radius(double t) const {
  if (t <= 0.0) return 0.0;
  return xi0_ * std::pow(energy_ * t * t / density_, 1.0 / (nu_ + 2.0));
}

PrimitiveState SedovSolution::post_shock(double t) const {
  const double R = shock_radius(t), Rdot = 2.0 / (nu_ + 2.0) * R / t;
  return {density_ * (gamma_ + 1.0) / (gamma_ - 1.0), 2.0 * Rdot / (gamma_ + 1.0),
          2.0 * density_ * Rdot * Rdot / (gamma_ + 1.0)};
}

PrimitiveState SedovSolution::at(double r, double t) const {
  const double R = shock_radius(t);
  if (!(R > 0.0) || r >= R) return {density_, 0.0, ambient_};
  const double Rdot = 2.0 / (nu_ + 2.0) * R / t;
  const double xi = r / R;
  // Below the table (xi < 1e-6): its last values; f ~ xi/gamma there, so u goes linearly to 0.
  if (xi <= std::exp(eta_.back()))
    return {density_ * g_.back(), Rdot * f_.back() * xi / std::exp(eta_.back()), density_ * Rdot * Rdot * h_.back()};
  // eta_ is uniform and decreasing: linear interpolation in ln xi.
  const double pos = std::log(xi) / eta_[1];
  const std::size_t j = std::min(static_cast<std::size_t>(pos), eta_.size() - 2);
  const double w = pos - static_cast<double>(j);
  auto lerp = [&](const std::vector<double>& v) { return (1.0 - w) * v[j] + w * v[j + 1]; };
  return {density_ * lerp(g_), Rdot * lerp(f_), density_ * Rdot * Rdot * lerp(h_)};
}

}  // namespace lpm
