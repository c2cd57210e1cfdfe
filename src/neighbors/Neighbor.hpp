#pragma once
// Pieces shared by every search method, so that all of them decide "within radius" with the
// very same floating-point expression and therefore return identical lists.
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/Box.hpp"
#include "geometry/Vec.hpp"

namespace lpm {

// A candidate found by a search: source index and squared (minimum-image) distance.
struct Neighbor {
  Index index;
  double distance2;

  friend bool operator<(const Neighbor& a, const Neighbor& b) {
    return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
  }
};

// "Within radius" means squared_distance(box, q, x) <= radius * radius, evaluated exactly as here.
template <int D>
double squared_distance(const Box<D>& box, const Vec<D>& q, const Vec<D>& x) {
  return box.displacement(q, x).squaredNorm();
}

// Throws std::invalid_argument unless radius is positive and finite and, on every periodic
// axis, the box has positive length and radius < half of it (minimum image needs it).
template <int D>
void check_search_radius(const Box<D>& box, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument("neighbour search radius must be positive and finite, got " +
                                std::to_string(radius));
  }
  for (int k = 0; k < D; ++k) {
    if (!box.periodic[k]) continue;
    const double L = box.hi[k] - box.lo[k];
    if (!(L > 0.0)) {
      throw std::invalid_argument("periodic axis " + std::to_string(k) + " has length " +
                                  std::to_string(L));
    }
    if (!(radius < 0.5 * L)) {
      throw std::invalid_argument("neighbour search radius " + std::to_string(radius) +
                                  " is not below half the periodic length " + std::to_string(L) +
                                  " of axis " + std::to_string(k));
    }
  }
}

// Margin added to the radius when bucketing or pre-selecting candidates, so that rounding in
// cell indices, wrapped coordinates or shifted periodic images (all of order 1e-16 * scale)
// can never lose a pair that passes the exact test above. It only costs a few extra candidates.
inline double search_slack(double radius, double coordinate_scale) {
  return 1e-9 * radius + 1e-12 * coordinate_scale;
}

}  // namespace lpm
