// Linear acoustics of a disk or ball with a free surface (reference/FreeSurfaceAcoustics.hpp):
// the mode series reproduces the initial pulse, keeps P = 0 on the surface, and conserves the
// acoustic energy.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "reference/FreeSurfaceAcoustics.hpp"

using namespace lpm;

namespace {

// The liquid disk's pulse: amplitude 1000, exp(-20 r^2), radius 1, c = sqrt(6 * 7000).
constexpr double kAmplitude = 1000.0, kWidth = 20.0, kRadius = 1.0, kDensity = 1.0;
const double kSound = std::sqrt(6.0 * 7000.0);

double pulse(double r) { return kAmplitude * std::exp(-kWidth * r * r); }

// int_0^R (p^2 / (2 rho c^2) + rho u^2 / 2) r^(D-1) dr by the midpoint rule on m cells.
double acoustic_energy(const FreeSurfaceAcoustics& s, double t, int m = 4000) {
  double e = 0.0;
  for (int k = 0; k < m; ++k) {
    const double r = (k + 0.5) * kRadius / m;
    const AcousticState a = acoustic_state(s, r, t);
    e += (a.pressure * a.pressure / (2.0 * kDensity * kSound * kSound) +
          0.5 * kDensity * a.radial_velocity * a.radial_velocity) *
         std::pow(r, s.dimension - 1) * kRadius / m;
  }
  return e;
}

}  // namespace

TEST_CASE("free-surface acoustics: the series is the pulse at t = 0, zero on the surface, energy kept",
          "[reference]") {
  for (int dimension : {2, 3}) {
    INFO("D = " << dimension);
    const FreeSurfaceAcoustics s = free_surface_acoustics(dimension, kRadius, kDensity, kSound, pulse);
    // The Gaussian's modes fall like exp(-k^2 / (4 * 20)); 80 modes reach k = 250, far below
    // round-off. What is left is the pulse's own value at the surface, 2e-9 of the amplitude,
    // which the series sets to zero there.
    double worst = 0.0;
    for (int k = 0; k <= 990; ++k) {
      const double r = k * 1e-3;
      worst = std::max(worst, std::abs(acoustic_state(s, r, 0.0).pressure - pulse(r)));
    }
    CHECK(worst < 1e-8 * kAmplitude);
    CHECK(acoustic_state(s, 0.3, 0.0).radial_velocity == 0.0);
    const double crossing = 2.0 * kRadius / kSound;
    double surface = 0.0;
    for (double t : {0.25, 0.5, 1.0, 2.5, 4.0}) surface = std::max(surface, std::abs(acoustic_state(s, kRadius, t * crossing).pressure));
    CHECK(surface < 1e-10 * kAmplitude);  // the zeros of J0 to 1e-15, of sin exactly
    // Energy: the modes are orthogonal, so its change is the midpoint rule's error (1e-7 here).
    const double e0 = acoustic_energy(s, 0.0);
    for (double t : {0.3, 1.0, 2.7}) CHECK(acoustic_energy(s, t * crossing) == Approx(e0).epsilon(1e-6));
  }
}
