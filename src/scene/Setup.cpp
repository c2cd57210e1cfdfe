#include "scene/Setup.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace lpm {
namespace {

template <int D>
PrimitiveShape<D> make_primitive(const ShapeSpec& s) {
  if (s.kind == "line" || s.kind == "box") return BoxShape<D>{to_vec<D>(s.lo), to_vec<D>(s.hi)};
  if (s.kind == "disk" || s.kind == "sphere") return Ball<D>{to_vec<D>(s.center), s.radius};
  if (s.kind == "annulus" || s.kind == "shell") return Shell<D>{to_vec<D>(s.center), s.inner_radius, s.radius};
  throw std::invalid_argument("unknown primitive shape " + s.kind);
}

template <int D>
void collect_parts(const ShapeSpec& s, std::vector<PrimitiveShape<D>>& out) {
  if (s.kind == "union") {
    for (const auto& p : s.parts) collect_parts<D>(p, out);
  } else {
    out.push_back(make_primitive<D>(s));
  }
}

// Mass per unit angle of the uniform cell [r - h/2, r + h/2] (cut at the axis) of a particle at
// radius r in radial geometry: rho (r_+^(a+1) - r_-^(a+1)) / (a+1), so that m V is the cell's
// exact volume per unit angle and the masses of a uniform fluid sum to its exact mass.
double shell_mass(int alpha, double rho, double r, double h) {
  const double lo = std::max(0.0, r - 0.5 * h), hi = r + 0.5 * h;
  return rho * (std::pow(hi, alpha + 1) - std::pow(lo, alpha + 1)) / (alpha + 1);
}

}  // namespace

template <int D>
Shape<D> make_shape(const ShapeSpec& s) {
  if (s.kind != "union") return std::visit([](const auto& p) -> Shape<D> { return p; }, make_primitive<D>(s));
  Union<D> u;
  collect_parts<D>(s, u.parts);
  return u;
}

template <int D>
InitialState<D> initial_state(const InitialSpec& in, const Eos& eos, const Vec<D>& x) {
  InitialState<D> st;
  st.density = in.state.density;
  st.pressure = in.state.pressure;
  st.velocity = to_vec<D>(in.state.velocity);
  if (in.kind == "gaussian_pulse") {
    st.pressure += in.amplitude * std::exp(-in.width * (x - to_vec<D>(in.center)).squaredNorm());
  } else if (in.kind == "riemann") {
    if (x[in.axis] >= in.position) {
      st.density = in.right.density;
      st.pressure = in.right.pressure;
      st.velocity = to_vec<D>(in.right.velocity);
    }
  } else if (in.kind == "sound_wave") {
    // Right-going linear wave: drho = A rho sin(kx), du = c drho/rho, dP = c^2 drho.
    const double c = sound_speed(eos, st.pressure, 1.0 / st.density);
    const double s = in.amplitude * std::sin(2.0 * std::numbers::pi * x[in.axis] / in.wavelength);
    st.velocity[in.axis] += c * s;
    st.pressure += c * c * st.density * s;
    st.density *= 1.0 + s;
  }
  return st;
}

template <int D>
Scene<D> build_scene(const ProblemSpec& spec) {
  Scene<D> scene;
  scene.box.lo = to_vec<D>(spec.lo);
  scene.box.hi = to_vec<D>(spec.hi);
  for (int k = 0; k < D; ++k) {
    scene.boundary[k] = spec.boundary[k];
    scene.box.periodic[k] = spec.boundary[k][0] == BoundaryKind::Periodic;
  }
  scene.spacing = spec.particles.spacing;
  for (std::size_t f = 0; f < spec.fluids.size(); ++f) {
    const FluidSpec& fs = spec.fluids[f];
    const LatticeKind lattice = lattice_kind_from_name(fs.lattice).value();
    const Shape<D> shape = make_shape<D>(fs.geometry);
    const InitialSpec& in = fs.initial;
    const Eos& eos = fs.eos;
    scene.materials.push_back(eos);
    // A Riemann problem with equal masses is two lattices: spacing h left of the discontinuity,
    // h (rho_L/rho_R)^(1/D) right of it. Both are centred in the shape's box, so the
    // discontinuity falls on a cell face of both when it does for one (e.g. at the box centre).
    struct Part {
      double spacing;
      int side;  // -1: x_axis < position, +1: x_axis >= position, 0: all
    };
    std::vector<Part> parts{{fs.spacing, 0}};
    if (in.kind == "riemann" && in.equal_mass)
      parts = {{fs.spacing, -1}, {fs.spacing * std::pow(in.state.density / in.right.density, 1.0 / D), +1}};
    for (Part part : parts) {
      // A box is split at the discontinuity and each side gets its own lattice, with its spacing
      // rounded to a whole number of cells along the axis: the discontinuity is then a cell face
      // of both (masses stay equal to within 1/(2n) for n cells). The conservative 1D form needs
      // this: its particles move with their faces, so a misplaced first particle would offset
      // the contact for all time (Lax: L1 of density stalled at 4e-4).
      Shape<D> part_shape = shape;
      if (const auto* box = std::get_if<BoxShape<D>>(&shape);
          box && part.side != 0 && in.position > box->lo[in.axis] && in.position < box->hi[in.axis]) {
        BoxShape<D> clipped = *box;
        (part.side < 0 ? clipped.hi : clipped.lo)[in.axis] = in.position;
        const double L = clipped.hi[in.axis] - clipped.lo[in.axis];
        part.spacing = L / std::max(1.0, std::round(L / part.spacing));
        part_shape = clipped;
      }
      auto points = lattice_points<D>(lattice, part.spacing, part_shape);
      if (part.side != 0) {
        std::erase_if(points, [&](const Vec<D>& x) { return (x[in.axis] >= in.position) != (part.side > 0); });
      }
      if (spec.particles.perturbation > 0) {
        perturb<D>(points, part.spacing,
                   Perturbation{spec.particles.perturbation, static_cast<std::uint64_t>(spec.particles.seed + f)});
      }
      const std::size_t first = scene.particles.size();
      fill_particles<D>(scene.particles, points, cell_volume(lattice, part.spacing),
                        [&](const Vec<D>& x) { return initial_state<D>(in, eos, x); }, static_cast<int>(f));
      if (spec.geometry_alpha != 0) {
        Particles<D>& p = scene.particles;
        for (std::size_t i = first; i < p.size(); ++i)
          p.m[i] = shell_mass(spec.geometry_alpha, 1.0 / p.V[i], p.x[i][0], part.spacing);
      }
    }
  }
  for (std::size_t i = 0; i < scene.particles.size(); ++i) {
    const int f = scene.particles.material[i];
    const Eos& eos = scene.materials[f];
    if (!is_valid_state(eos, scene.particles.P[i], scene.particles.V[i]))
      throw ConfigError(fmt::format("{}: fluid.{}.initial: gives an invalid state at x = ({}): P = {}, V = {} (P must exceed {})",
                                    spec.path, f, fmt::join(scene.particles.x[i].data(), scene.particles.x[i].data() + D, ", "),
                                    scene.particles.P[i], scene.particles.V[i], pressure_floor(eos)));
  }
  return scene;
}

#define LPM_INSTANTIATE(D)                                                                   \
  template Shape<D> make_shape<D>(const ShapeSpec&);                                         \
  template InitialState<D> initial_state<D>(const InitialSpec&, const Eos&, const Vec<D>&); \
  template Scene<D> build_scene<D>(const ProblemSpec&);
LPM_INSTANTIATE(1)
LPM_INSTANTIATE(2)
LPM_INSTANTIATE(3)
#undef LPM_INSTANTIATE

}  // namespace lpm
