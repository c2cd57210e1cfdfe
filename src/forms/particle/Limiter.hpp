#pragma once
// Limiter of the method-of-lines right-hand side, applied to one characteristic at one particle
// along one axis. The rate of a characteristic w moving with speed +-c is -(+-c) d, where d is
// its derivative taken from the upwind side. Unlimited, d is the high-order upwind(-biased) WLS
// derivative. Limited:
//
//   d = high                       when the one-sided curvatures agree (smooth point, below)
//   d = clamp(high, 0, 2 up)       otherwise (the interval between 0 and 2 up)
//
// with `up` the first-order one-sided slope on the upwind side. The bound is Harten's
// semi-discrete TVD condition in 1D: w_i' = -C (w_i - w_up) with 0 <= C <= 2 c / h does not
// increase the total variation, and SSP Runge-Kutta keeps that for c dt / h <= 1/2 (points
// exempted by the smooth-point test are outside this argument; in 2D/3D `up` is a first-order
// least-squares slope rather than a neighbour difference). It is what removes the
// over- and undershoots of high-order stencils at shocks (a downwind point of an upwind-biased
// stencil, or the second-order upwind overshoot ahead of a jump, gives d of the wrong sign).
//
// The smooth-point test is the curvature half of `smooth_extremum` in scheme/Upwind.hpp
// (one-sided second derivatives of equal sign within a factor 2), applied at every point and
// not only where the slopes change sign: within about one spacing of a smooth crest the slopes
// still agree in sign but `high` exceeds 2 up, and clipping there costs a whole order (each
// particle the crest passes collects an O(h^2) error). Across a shock the curvature on the side
// of the jump is O(1/h) larger than on the other side, so shocks are limited. smooth_extremum
// itself cannot be reused for this because it returns false whenever the slopes agree in sign.
#include <algorithm>
#include <cmath>

namespace lpm {

// One-sided second derivatives of one sign, the smaller at least half the larger.
inline bool consistent_curvature(double curv_up, double curv_down) {
  if (curv_up * curv_down <= 0.0) return false;
  const double a = std::abs(curv_up), b = std::abs(curv_down);
  return std::min(a, b) >= 0.5 * std::max(a, b);
}

// The limited upwind derivative of one characteristic (see the top of this file).
inline double limited_upwind_derivative(double high, double up, double curv_up, double curv_down) {
  if (consistent_curvature(curv_up, curv_down)) return high;
  return std::clamp(high, std::min(0.0, 2.0 * up), std::max(0.0, 2.0 * up));
}

}  // namespace lpm
