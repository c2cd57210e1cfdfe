#pragma once
// Geometries that lattices are clipped to: boxes (a line in 1D), balls (disk, sphere), shells
// (annulus, spherical shell) and unions of these.
//
// Boundary rule: every shape is half-open at its upper end, "lower boundary in, upper boundary
// out", along each axis for a box ([lo, hi)) and along the radius for round shapes (ball
// r in [0, R), shell r in [r_inner, r_outer)). With this one rule, shapes that touch tile without
// gaps or doubled points: a periodic box of length L = n h holds exactly n lattice points per
// axis whatever the lattice offset, two boxes sharing a face split the points on it, and a ball of
// radius R1 plus a shell [R1, R2) hold exactly the points of a ball of radius R2. contains(x, tol)
// shifts every boundary inwards by tol, so a point whose coordinate equals a boundary up to
// rounding is decided the same way at both ends; lattice_points passes
// tol = boundary_tolerance * spacing. (Ball<1> is the open interval (c - R, c + R): the radius
// rule makes both ends "upper"; problem files use a box for 1D lines.)
#include <algorithm>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "geometry/Box.hpp"
#include "geometry/Vec.hpp"

namespace lpm {

// Relative to the lattice spacing: boundary points within this fraction of h count as on it.
inline constexpr double boundary_tolerance = 1e-12;

template <int D>
struct BoxShape {
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();

  bool contains(const Vec<D>& x, double tol = 0.0) const {
    for (int k = 0; k < D; ++k) {
      if (x[k] < lo[k] - tol || x[k] >= hi[k] - tol) return false;
    }
    return true;
  }
  Box<D> bounding_box() const { return Box<D>{lo, hi, {}}; }
};

// The 1D line [a, b) of a problem file.
using Segment = BoxShape<1>;

template <int D>
struct Ball {
  Vec<D> center = Vec<D>::Zero();
  double radius = 1.0;

  bool contains(const Vec<D>& x, double tol = 0.0) const { return (x - center).norm() < radius - tol; }
  Box<D> bounding_box() const {
    return Box<D>{(center.array() - radius).matrix(), (center.array() + radius).matrix(), {}};
  }
};

template <int D>
struct Shell {
  Vec<D> center = Vec<D>::Zero();
  double r_inner = 0.5;
  double r_outer = 1.0;

  bool contains(const Vec<D>& x, double tol = 0.0) const {
    const double r = (x - center).norm();
    return r >= r_inner - tol && r < r_outer - tol;
  }
  Box<D> bounding_box() const {
    return Box<D>{(center.array() - r_outer).matrix(), (center.array() + r_outer).matrix(), {}};
  }
};

template <int D>
using PrimitiveShape = std::variant<BoxShape<D>, Ball<D>, Shell<D>>;

// Unions hold primitives only; a union of unions is the union of all their parts.
template <int D>
struct Union {
  std::vector<PrimitiveShape<D>> parts;

  bool contains(const Vec<D>& x, double tol = 0.0) const {
    return std::any_of(parts.begin(), parts.end(), [&](const PrimitiveShape<D>& p) {
      return std::visit([&](const auto& s) { return s.contains(x, tol); }, p);
    });
  }
  // An empty union contains nothing; its box is the degenerate box at the origin.
  Box<D> bounding_box() const {
    Box<D> bb{Vec<D>::Zero(), Vec<D>::Zero(), {}};
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Box<D> b = std::visit([](const auto& s) { return s.bounding_box(); }, parts[i]);
      bb.lo = i == 0 ? b.lo : Vec<D>(bb.lo.cwiseMin(b.lo));
      bb.hi = i == 0 ? b.hi : Vec<D>(bb.hi.cwiseMax(b.hi));
    }
    return bb;
  }
};

template <int D>
using Shape = std::variant<BoxShape<D>, Ball<D>, Shell<D>, Union<D>>;

template <int D>
bool contains(const Shape<D>& shape, const Vec<D>& x, double tol = 0.0) {
  return std::visit([&](const auto& s) { return s.contains(x, tol); }, shape);
}

template <int D>
Box<D> bounding_box(const Shape<D>& shape) {
  return std::visit([](const auto& s) { return s.bounding_box(); }, shape);
}

// Names of shapes in problem files: "line" (1D), "box" (any D), "disk" and "annulus" (2D),
// "sphere" and "shell" (3D), "union" (any D).
inline std::vector<std::string> shape_kinds() {
  return {"line", "box", "disk", "sphere", "annulus", "shell", "union"};
}

// Whether a shape name of shape_kinds() may be used in a problem of dimension dim.
inline bool shape_kind_allowed(std::string_view kind, int dim) {
  if (kind == "box" || kind == "union") return dim >= 1 && dim <= 3;
  if (kind == "line") return dim == 1;
  if (kind == "disk" || kind == "annulus") return dim == 2;
  if (kind == "sphere" || kind == "shell") return dim == 3;
  return false;
}

}  // namespace lpm
