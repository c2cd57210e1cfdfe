#include "reference/FreeSurfaceAcoustics.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lpm {

namespace {

// phi_n and psi_n of the dimension at x = k r.
double phi(int dimension, double x) {
  if (dimension == 2) return std::cyl_bessel_j(0.0, x);
  return x == 0.0 ? 1.0 : std::sin(x) / x;
}
double psi(int dimension, double x) {
  if (dimension == 2) return std::cyl_bessel_j(1.0, x);
  if (x < 1e-4) return x / 3.0;  // j1(x) = x/3 - x^3/30 + ...
  return std::sin(x) / (x * x) - std::cos(x) / x;
}

// The n-th zero (n >= 1) of phi: 3D n pi; 2D the zero of J0 from McMahon's estimate
// (n - 1/4) pi refined by Newton's method (J0' = -J1).
double zero_of_phi(int dimension, int n) {
  if (dimension == 3) return n * std::numbers::pi;
  double x = (n - 0.25) * std::numbers::pi;
  for (int it = 0; it < 50; ++it) {
    const double step = std::cyl_bessel_j(0.0, x) / -std::cyl_bessel_j(1.0, x);
    x -= step;
    if (std::abs(step) < 1e-15 * x) break;
  }
  return x;
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre polynomial).
void gauss_legendre(int m, std::vector<double>& x, std::vector<double>& w) {
  x.resize(m);
  w.resize(m);
  for (int i = 0; i < m; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (m + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = 0.0;
      for (int j = 0; j < m; ++j) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j + 1.0) * z * p1 - j * p2) / (j + 1.0);
      }
      dp = m * (z * p0 - p1) / (z * z - 1.0);
      const double step = p0 / dp;
      z -= step;
      if (std::abs(step) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

}  // namespace

FreeSurfaceAcoustics free_surface_acoustics(int dimension, double radius, double density, double sound_speed,
                                            const std::function<double(double)>& p0, int modes) {
  if ((dimension != 2 && dimension != 3) || !(radius > 0.0) || !(density > 0.0) || !(sound_speed > 0.0) || modes < 1)
    throw std::invalid_argument("free_surface_acoustics: needs D = 2 or 3 and positive radius, density, sound speed");
  FreeSurfaceAcoustics s{dimension, radius, density, sound_speed, {}, {}};
  // Quadrature on panels: the highest mode has about `modes` half-waves over [0, R].
  const int panels = 4 * modes, per_panel = 8;
  std::vector<double> gx, gw;
  gauss_legendre(per_panel, gx, gw);
  for (int n = 1; n <= modes; ++n) {
    const double k = zero_of_phi(dimension, n) / radius;
    double num = 0.0, den = 0.0;
    for (int q = 0; q < panels; ++q) {
      const double lo = radius * q / panels, half = 0.5 * radius / panels;
      for (int g = 0; g < per_panel; ++g) {
        const double r = lo + half * (1.0 + gx[g]);
        const double weight = half * gw[g] * std::pow(r, dimension - 1);
        const double f = phi(dimension, k * r);
        num += weight * p0(r) * f;
        den += weight * f * f;
      }
    }
    s.k.push_back(k);
    s.a.push_back(num / den);
  }
  return s;
}

AcousticState acoustic_state(const FreeSurfaceAcoustics& s, double r, double t) {
  AcousticState out{0.0, 0.0};
  for (std::size_t n = 0; n < s.k.size(); ++n) {
    const double x = s.k[n] * r, w = s.sound_speed * s.k[n] * t;
    out.pressure += s.a[n] * phi(s.dimension, x) * std::cos(w);
    out.radial_velocity += s.a[n] * psi(s.dimension, x) * std::sin(w) / (s.density * s.sound_speed);
  }
  return out;
}

}  // namespace lpm
