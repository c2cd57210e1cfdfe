// The problem kinds' registry and the Kelvin-Helmholtz kind's initial state.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <set>

#include "io/config/ProblemConfig.hpp"
#include "problems/Kind.hpp"
#include "problems/ProblemReference.hpp"
#include "problems/Registry.hpp"
#include "scene/Setup.hpp"

using namespace lpm;

namespace {

ProblemSpec problem(const std::string& file, const std::vector<std::string>& overrides) {
  return read_problem(std::string(LPM_PROBLEMS_DIR) + "/" + file, overrides);
}

std::string error_of(const std::string& file, const std::vector<std::string>& overrides) {
  try {
    problem(file, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("Problem kinds: one registry entry each, every one found by its name", "[problems]") {
  std::set<std::string> names;
  for (const KindEntry& k : problem_kinds()) {
    CHECK(names.insert(k.name).second);
    CHECK(find_problem_kind(k.name) == &k);
    CHECK(!k.summary.empty());
    CHECK(k.read != nullptr);
  }
  CHECK(find_problem_kind("no_such_kind") == nullptr);
  CHECK(problem_kind_names().size() == problem_kinds().size());
  CHECK(error_of("sod_1d.toml", {"fluid.0.initial.kind=no_such_kind"}).find("is not one of") != std::string::npos);
}

// McNally, Lyra & Passy (2012), eqs. 1-4 with their constants: the profile's values at the
// interfaces and between them, continuity across y = 1/4, 1/2, 3/4 and the periodic seam, the seed.
TEST_CASE("Kelvin-Helmholtz kind: McNally's profile and seed", "[problems]") {
  const ProblemSpec spec = problem("kelvin_helmholtz_2d.toml", {});
  const ProblemKind& kh = *spec.fluids[0].initial;
  const double L = 0.025, e = std::exp(-0.25 / L);
  auto at = [&](double x, double y) { return kh.state(Vec<2>(x, y)); };
  // Reference values, written from the paper's piecewise form (regions y < 1/4, < 1/2, < 3/4, < 1).
  auto mcnally = [&](double y) {
    const double rho_m = -0.5, u_m = 0.5;
    if (y < 0.25) return std::pair{1.0 - rho_m * std::exp((y - 0.25) / L), 0.5 - u_m * std::exp((y - 0.25) / L)};
    if (y < 0.5) return std::pair{2.0 + rho_m * std::exp((0.25 - y) / L), -0.5 + u_m * std::exp((0.25 - y) / L)};
    if (y < 0.75) return std::pair{2.0 + rho_m * std::exp(-(0.75 - y) / L), -0.5 + u_m * std::exp(-(0.75 - y) / L)};
    return std::pair{1.0 - rho_m * std::exp(-(y - 0.75) / L), 0.5 - u_m * std::exp(-(y - 0.75) / L)};
  };
  for (double y = 0.0; y < 1.0; y += 1.0 / 97.0) {
    const auto [rho, u] = mcnally(y);
    CHECK(at(0.3, y).density == Approx(rho).epsilon(1e-14));
    CHECK(at(0.3, y).velocity[0] == Approx(u).margin(1e-14));
    CHECK(at(0.3, y).pressure == 2.5);
  }
  CHECK(at(0.0, 0.25).density == Approx(1.5).epsilon(1e-14));
  CHECK(at(0.0, 0.25).velocity[0] == Approx(0.0).margin(1e-14));
  for (double y : {0.25, 0.5, 0.75}) {
    CHECK(at(0.1, y - 1e-12).density == Approx(at(0.1, y + 1e-12).density).epsilon(1e-9));
    CHECK(at(0.1, y - 1e-12).velocity[0] == Approx(at(0.1, y + 1e-12).velocity[0]).margin(1e-9));
  }
  CHECK(at(0.1, 0.0).density == Approx(1.0 + 0.5 * e).epsilon(1e-14));
  CHECK(at(0.1, 1.0 - 1e-12).density == Approx(at(0.1, 0.0).density).epsilon(1e-9));
  for (double x : {0.0, 0.1, 0.3, 0.77})
    CHECK(at(x, 0.4).velocity[1] == Approx(0.01 * std::sin(4.0 * std::numbers::pi * x)).margin(1e-15));
  // No exact solution of its own, and none from the grid solver in a periodic 2D box.
  CHECK(!make_reference<2>(spec, 0.5));
  CHECK_THROWS_AS(make_reference<2>(problem("kelvin_helmholtz_2d.toml", {"reference.kind=exact"}), 0.5), ConfigError);
  // The set-up: masses follow the density on the one lattice; the total is the profile's mass.
  const Scene<2> scene = build_scene<2>(problem("kelvin_helmholtz_2d.toml", {"particles.spacing=0.015625"}));
  double mass = 0.0;
  for (double m : scene.particles.m) mass += m;
  // The exact mass is 1.5: outside 0.5 + L (1 - e), inside 1 - L (1 - e). The lattice's midpoint
  // sum errs by O(h^2) times the jumps of the profile's first derivative: there are none (C1), so
  // by O(h^2 L^-2 e^{...}) smaller terms; 1e-4 holds at h = 1/64 with margin.
  CHECK(mass == Approx(1.5).epsilon(1e-4));
}

TEST_CASE("Kelvin-Helmholtz kind: its keys are checked", "[problems][config]") {
  CHECK(error_of("kelvin_helmholtz_2d.toml", {"fluid.0.initial.upper=0.2"}).find("fluid.0.initial.upper") !=
        std::string::npos);
  CHECK(error_of("kelvin_helmholtz_2d.toml", {"fluid.0.initial.smoothing=0"}).find("must be > 0") != std::string::npos);
  CHECK(error_of("kelvin_helmholtz_2d.toml", {"fluid.0.initial.density_2=-1"}).find("density_2") != std::string::npos);
  CHECK(error_of("sod_1d.toml", {"fluid.0.initial.kind=kelvin_helmholtz"}).find("needs dimension >= 2") !=
        std::string::npos);
}

// The rotating disk: rigid rotation, uniform density and the centrifugal balance
// P = P_s + rho Omega^2 (r^2 - R^2) / 2 at the file's values (rho 1, Omega 1.025, R 1, P_s 0), and
// dP/dr = rho Omega^2 r, the balance itself, by a centred difference (exact for a quadratic, so
// only rounding is left: 1e-9 of rho Omega^2 r at a step of 1e-4).
TEST_CASE("Rotating disk kind: rigid rotation in centrifugal balance, exact at any time", "[problems]") {
  const ProblemSpec spec = problem("rotating_liquid_disk_2d.toml", {});
  const ProblemKind& disk = *spec.fluids[0].initial;
  const double omega = 1.025, rho = 1.0;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.3, -0.2}, {-0.7, 0.5}, {0.0, 1.0}}) {
    const InitialState<2> s = disk.state(Vec<2>(x, y));
    const double r2 = x * x + y * y;
    CHECK(s.density == rho);
    CHECK(s.velocity[0] == Approx(-omega * y).margin(1e-15));
    CHECK(s.velocity[1] == Approx(omega * x).margin(1e-15));
    CHECK(s.pressure == Approx(0.5 * rho * omega * omega * (r2 - 1.0)).margin(1e-15));
    const double r = std::sqrt(r2), d = 1e-4;
    if (r > 0.1) {
      const Vec<2> e(x / r, y / r);
      const double dPdr = (disk.state(Vec<2>((r + d) * e)).pressure - disk.state(Vec<2>((r - d) * e)).pressure) / (2 * d);
      CHECK(dPdr == Approx(rho * omega * omega * r).epsilon(1e-9));
    }
  }
  CHECK(disk.state(Vec<2>(0.6, 0.8)).pressure == Approx(0.0).margin(1e-15));  // P_s on the surface
  // The reference at t: the same field at a fixed point (particles move along their circles).
  const auto ref = make_reference<2>(spec, 0.37);
  REQUIRE(ref);
  CHECK(ref->name == "exact_rotating_disk");
  const ReferenceState<2> r = ref->at(Vec<2>(0.3, -0.2));
  CHECK(r.velocity[0] == Approx(0.2 * omega));
  CHECK(r.velocity[1] == Approx(0.3 * omega));
  CHECK(r.pressure == Approx(0.5 * omega * omega * (0.13 - 1.0)));
  // A surface pressure P_s = vacuum pressure shifts the whole profile.
  const ProblemSpec raised = problem("rotating_liquid_disk_2d.toml", {"boundary.vacuum_pressure=5.0"});
  CHECK(raised.fluids[0].initial->state(Vec<2>(0.0, 0.0)).pressure == Approx(5.0 - 0.5 * omega * omega));
}

TEST_CASE("Rotating disk kind: its keys and set-up are checked", "[problems][config]") {
  auto message = [](const std::vector<std::string>& sets) { return error_of("rotating_liquid_disk_2d.toml", sets); };
  CHECK(message({"fluid.0.initial.radius=0.9"}).find("fluid.0.initial.radius: must equal the disk's radius") !=
        std::string::npos);
  CHECK(message({"fluid.0.initial.center=[0.1, 0.0]"}).find("fluid.0.initial.center: must equal the disk's centre") !=
        std::string::npos);
  CHECK(message({"fluid.0.initial.density=0"}).find("fluid.0.initial.density: must be > 0") != std::string::npos);
  CHECK(message({"fluid.0.initial.omega=nan"}).find("fluid.0.initial.omega") != std::string::npos);
  CHECK(message({"fluid.0.initial.omega=\"fast\""}).find("fluid.0.initial.omega") != std::string::npos);
  // Omega^2 / 2 = 7000 puts the centre at -Pinf, the stiffened gas's floor.
  CHECK(message({"fluid.0.initial.omega=118.33"}).find("is not a valid state") != std::string::npos);
  CHECK(message({"fluid.0.initial.omega=118.32"}).empty());
  CHECK(message({"fluid.0.geometry={shape=\"box\", lo=[-1.0, -1.0], hi=[1.0, 1.0]}"}).find("needs the fluid's geometry to be a disk") !=
        std::string::npos);
  CHECK(message({"boundary.free_surface=false", "boundary.x=\"wall\"", "boundary.y=\"wall\""})
            .find("needs boundary.free_surface = true") != std::string::npos);
  CHECK(message({"fluid.0.initial.speed=1.0"}).find("speed") != std::string::npos);  // unknown key
  CHECK(error_of("sod_1d.toml", {"fluid.0.initial.kind=rotating_disk"}).find("2D only") != std::string::npos);
  CHECK(error_of("sod_3d.toml", {"fluid.0.initial.kind=rotating_disk"}).find("2D only") != std::string::npos);
}
