// rotating_disk: a 2D disk of fluid of radius R in rigid rotation, u = Omega (-(y - y_c), x - x_c),
// with a free surface at r = R against vacuum at the pressure P_s = boundary.vacuum_pressure. The
// density is uniform (the `density` key) and the pressure is in centrifugal balance,
// dP/dr = rho Omega^2 r, so P(r) = P_s + rho Omega^2 (r^2 - R^2) / 2: below P_s inside, P_s on the
// surface. Uniform density with this pressure is an exact steady state of the Euler equations for
// any EOS (the entropy varies with r, but rigid rotation carries every particle along its circle,
// u . grad = Omega d/dtheta annihilates every radial field, and div u = 0), so no linearisation is
// made: the density is exactly uniform and P exactly the balance.
// Exact: the initial state rotated by Omega t. Particles move along their circles; at a fixed point
// the density, pressure and velocity are those of t = 0 (the state is axisymmetric and the
// velocity field is the same rotating field), which is what exact_at returns.
#include <cmath>

#include <fmt/format.h>

#include "problems/Kinds.hpp"
#include "problems/Read.hpp"

namespace lpm {
namespace {

class RotatingDisk final : public KindBase<RotatingDisk> {
 public:
  double density = 1.0, omega = 0.0, radius = 1.0, surface_pressure = 0.0;
  std::vector<double> center;

  template <int D>
  InitialState<D> state_at(const Vec<D>& x) const {
    InitialState<D> st;
    st.density = density;
    if constexpr (D == 2) {  // the reader allows 2D only
      const double dx = x[0] - center[0], dy = x[1] - center[1];
      st.pressure = pressure_at(dx * dx + dy * dy);
      st.velocity[0] = -omega * dy;
      st.velocity[1] = omega * dx;
    }
    return st;
  }

  // The reader has checked that the fluid is this disk with a free surface at P_s, so the rotation
  // is exact whenever it is asked for.
  template <int D>
  std::optional<ReferenceSolution<D>> exact_at(const ReferenceInput<D>&) const {
    if constexpr (D != 2) {
      return std::nullopt;
    } else {
      const RotatingDisk k = *this;
      return ReferenceSolution<D>{"exact_rotating_disk", [k](const Vec<D>& x) {
                                    const InitialState<D> s = k.state_at<D>(x);
                                    return ReferenceState<D>{s.density, s.pressure, s.velocity};
                                  }};
    }
  }

  double pressure_at(double r2) const { return surface_pressure + 0.5 * density * omega * omega * (r2 - radius * radius); }
};

std::shared_ptr<const ProblemKind> read(const Section& s, const KindInput& in) {
  auto k = std::make_shared<RotatingDisk>();
  s.require(in.dimension == 2, "kind", "rotating_disk is 2D only");
  const ShapeSpec* g = in.geometry;
  s.require(g != nullptr && g->kind == "disk", "kind",
            fmt::format("rotating_disk needs the fluid's geometry to be a disk (shape = \"disk\"), got \"{}\"",
                        g ? g->kind : std::string("none")));
  s.require(in.free_surface, "kind",
            "rotating_disk needs boundary.free_surface = true (the disk's edge is a free surface at "
            "boundary.vacuum_pressure)");
  k->density = s.number("density", "Uniform density rho = 1/V.");
  s.require(k->density > 0 && std::isfinite(k->density), "density", fmt::format("must be > 0, got {}", k->density));
  k->omega = s.number("omega",
                      "Angular velocity Omega (counter-clockwise for > 0): u = Omega (-(y - y_c), x - x_c); flow Mach "
                      "number |Omega| R / c.");
  s.require(std::isfinite(k->omega), "omega", "must be a finite number");
  // radius and center restate the disk's: the balance puts P = P_s at r = radius, which must be the
  // fluid's edge, so any other value is an error rather than a second, inconsistent disk.
  k->radius = s.number("radius", g->radius,
                       "Radius R of the free surface, where P = P_s (boundary.vacuum_pressure); must be the disk's "
                       "radius (fluid.geometry.radius, the default).");
  s.require(k->radius == g->radius, "radius",
            fmt::format("must equal the disk's radius {} (fluid.geometry.radius), got {}", g->radius, k->radius));
  k->center = s.has("center")
                  ? read_vector(s, "center", 2, "Centre of the rotation; must be the disk's centre (fluid.geometry.center, the default).")
                  : g->center;
  s.require(k->center == g->center, "center",
            fmt::format("must equal the disk's centre [{}] (fluid.geometry.center)", fmt::join(g->center, ", ")));
  k->surface_pressure = in.vacuum_pressure;
  const double centre_pressure = k->pressure_at(0.0);
  s.require(is_valid_state(in.eos, centre_pressure, 1.0 / k->density), "omega",
            fmt::format("the pressure at the centre, P_s - rho Omega^2 R^2 / 2 = {}, is not a valid state of the EOS "
                        "(P must exceed {}; P_s = boundary.vacuum_pressure = {})",
                        centre_pressure, pressure_floor(in.eos), in.vacuum_pressure));
  s.require(is_valid_state(in.eos, k->surface_pressure, 1.0 / k->density), "density",
            fmt::format("rho = {} at the surface pressure P_s = {} is not a valid state of the EOS", k->density,
                        k->surface_pressure));
  return k;
}

}  // namespace

KindEntry rotating_disk_kind() {
  return {"rotating_disk",
          "2D disk in rigid rotation Omega, uniform density, P = P_s + rho Omega^2 (r^2 - R^2) / 2 in centrifugal "
          "balance, free surface at P_s = boundary.vacuum_pressure",
          "exact (the initial state rotated by Omega t)", read};
}

}  // namespace lpm
