#include "reference/ProblemReference.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "reference/GridSolver.hpp"
#include "scene/Setup.hpp"

namespace lpm {
namespace {

PrimitiveState primitive(const FluidState& s, int axis) { return {s.density, s.velocity.at(axis), s.pressure}; }

// A 1D profile along `axis`, other velocity components taken from the initial state.
template <int D>
ReferenceState<D> along(const PrimitiveState& s, int axis, const Vec<D>& background_velocity) {
  ReferenceState<D> r{s.rho, s.p, background_velocity};
  r.velocity[axis] = s.u;
  return r;
}

}  // namespace

template <int D>
std::optional<ReferenceSolution<D>> make_reference(const ProblemSpec& spec, double t) {
  const std::string& want = spec.reference.kind;
  if (want == "none" || spec.fluids.size() != 1) {
    if (want == "exact" || want == "grid")
      throw ConfigError(fmt::format("{}: reference.kind: \"{}\" needs a problem with exactly one fluid", spec.path, want));
    return std::nullopt;
  }
  const FluidSpec& f = spec.fluids[0];
  const InitialSpec& in = f.initial;
  const RiemannMaterial mat = riemann_material(f.eos);
  // In radial geometry only a fluid at rest with uniform pressure is an exact solution.
  const bool radial = spec.geometry_alpha != 0;
  const bool at_rest = std::all_of(in.state.velocity.begin(), in.state.velocity.end(), [](double v) { return v == 0.0; });
  const bool exact_known = radial ? in.kind == "uniform" && at_rest
                                  : in.kind == "uniform" || in.kind == "riemann" || in.kind == "sound_wave";
  if (want == "exact" && !exact_known)
    throw ConfigError(fmt::format("{}: reference.kind: initial kind \"{}\" has no exact solution{}; use \"grid\"",
                                  spec.path, in.kind, radial ? " in radial geometry" : ""));
  const Vec<D> u0 = to_vec<D>(in.state.velocity);
  ReferenceSolution<D> ref;
  if (exact_known && want != "grid") {
    if (in.kind == "uniform") {
      const ReferenceState<D> s{in.state.density, in.state.pressure, u0};
      ref.name = "exact_uniform";
      ref.at = [s](const Vec<D>&) { return s; };
    } else if (in.kind == "riemann") {
      auto sol = std::make_shared<ExactRiemannSolution>(
          solve_riemann(primitive(in.state, in.axis), primitive(in.right, in.axis), mat));
      const int axis = in.axis;
      const double x0 = in.position;
      ref.name = "exact_riemann";
      ref.at = [sol, axis, x0, t, u0](const Vec<D>& x) { return along<D>(sol->sample(x[axis], t, x0), axis, u0); };
    } else {
      const double rho = in.state.density, P = in.state.pressure;
      const double c = sound_speed(f.eos, P, 1.0 / rho);
      const int axis = in.axis;
      const double A = in.amplitude, k = 2.0 * std::numbers::pi / in.wavelength;
      ref.name = "linear_sound_wave";
      ref.at = [=](const Vec<D>& x) {
        const double w = A * std::sin(k * (x[axis] - (u0[axis] + c) * t));
        return along<D>(PrimitiveState{rho * (1 + w), u0[axis] + c * w, P + c * c * rho * w}, axis, u0);
      };
    }
    return ref;
  }

  // Fine-grid reference: in 1D on the problem's own box; in 2D/3D for radially symmetric pulses,
  // on r in [0, R] with the cylindrical/spherical source terms.
  GridSolverOptions opt;
  opt.cells = static_cast<int>(spec.reference.grid_cells);
  using B = GridSolverOptions::Boundary;
  auto boundary = [](BoundaryKind k) {
    return k == BoundaryKind::Periodic ? B::Periodic : k == BoundaryKind::Wall ? B::Reflective : B::Transmissive;
  };
  Vec<D> origin = Vec<D>::Zero();
  if (D == 1) {
    // The grid solver has no free surface (its transmissive side is a fluid continuing beyond
    // the box), so a radial problem with a free surface has no grid reference.
    const bool free_side = spec.boundary[0][0] == BoundaryKind::FreeSurface || spec.boundary[0][1] == BoundaryKind::FreeSurface;
    if (radial && free_side) {
      if (want == "auto") return std::nullopt;
      throw ConfigError(fmt::format("{}: reference.kind: no grid reference for a radial problem with a free surface",
                                    spec.path));
    }
    opt.x_lo = spec.lo[0];
    opt.x_hi = spec.hi[0];
    opt.left = boundary(spec.boundary[0][0]);
    opt.right = boundary(spec.boundary[0][1]);
    opt.geometry_alpha = spec.geometry_alpha;
  } else {
    const bool periodic = std::any_of(spec.boundary.begin(), spec.boundary.begin() + D,
                                      [](const auto& b) { return b[0] == BoundaryKind::Periodic; });
    if (in.kind != "gaussian_pulse" || periodic) {
      if (want == "auto") return std::nullopt;
      throw ConfigError(fmt::format("{}: reference.kind: no {}D grid reference for initial kind \"{}\"{}", spec.path, D,
                                    in.kind, periodic ? " in a periodic box" : ""));
    }
    origin = to_vec<D>(in.center);
    double rmax = 0.0;
    for (int k = 0; k < D; ++k) rmax += std::pow(std::max(spec.hi[k] - origin[k], origin[k] - spec.lo[k]), 2);
    opt.x_lo = 0.0;
    opt.x_hi = std::sqrt(rmax);
    opt.left = B::Reflective;
    opt.right = B::Transmissive;
    opt.geometry_alpha = D - 1;
  }
  const Eos eos = f.eos;
  auto initial = [&](double s) {
    Vec<D> x = origin;
    x[0] += s;
    const InitialState<D> st = initial_state<D>(in, eos, x);
    return PrimitiveState{st.density, st.velocity[0], st.pressure};
  };
  auto grid = std::make_shared<GridSolution>(solve_on_grid(opt, mat, initial, t));
  ref.name = fmt::format("grid_plm_hllc_{}", opt.cells);
  ref.at = [grid, origin](const Vec<D>& x) {
    if (D == 1) return along<D>(interpolate(*grid, x[0]), 0, Vec<D>::Zero());
    const Vec<D> d = x - origin;
    const double r = d.norm();
    const PrimitiveState s = interpolate(*grid, r);
    return ReferenceState<D>{s.rho, s.p, r > 0 ? Vec<D>(d * (s.u / r)) : Vec<D>(Vec<D>::Zero())};
  };
  return ref;
}

template std::optional<ReferenceSolution<1>> make_reference<1>(const ProblemSpec&, double);
template std::optional<ReferenceSolution<2>> make_reference<2>(const ProblemSpec&, double);
template std::optional<ReferenceSolution<3>> make_reference<3>(const ProblemSpec&, double);

}  // namespace lpm
