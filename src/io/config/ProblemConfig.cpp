#include "io/config/ProblemConfig.hpp"

#include "scene/Lattice.hpp"
#include "forms/Registry.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "problems/Read.hpp"
#include "problems/Registry.hpp"
#include "scheme/PairwiseFlux.hpp"
#include "scheme/Sweep.hpp"
#include "time/ArkodeOptions.hpp"
#include "time/NativeStepper.hpp"
#include "wls/Options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

namespace lpm {

const std::vector<std::string>& integrator_names() {
  static const std::vector<std::string> v{"native", "arkode"};
  return v;
}
const std::vector<std::string>& output_field_names() {
  static const std::vector<std::string> v{"velocity", "pressure", "density", "specific_volume", "internal_energy",
                                          "material"};
  return v;
}

const std::vector<std::string>& geometry_names() {
  static const std::vector<std::string> v{"planar", "cylindrical", "spherical"};
  return v;
}

namespace {

std::vector<std::string> with_kernel(std::vector<std::string> names) {
  names.emplace_back("kernel");  // the 2D/3D conservative form's kernel volumes (PairwiseOptions)
  return names;
}


ShapeSpec read_shape(const Section& g, int dim) {
  ShapeSpec s;
  s.kind = g.choice("shape", shape_kinds(), "Geometry of the fluid object.");
  g.require(shape_kind_allowed(s.kind, dim), "shape", fmt::format("shape \"{}\" does not exist in {}D", s.kind, dim));
  if (s.kind == "line" || s.kind == "box") {
    s.lo = read_vector(g, "lo", dim, "Lower corner.");
    s.hi = read_vector(g, "hi", dim, "Upper corner.");
    for (int k = 0; k < dim; ++k) g.require(s.hi[k] > s.lo[k], "hi", "must exceed lo in every component");
  } else if (s.kind == "union") {
    auto parts = g.tables("parts");
    g.require(!parts.empty(), "parts", "a union needs at least one part ([[...parts]])");
    for (auto& p : parts) s.parts.push_back(read_shape(p, dim));
  } else {
    s.center = read_vector(g, "center", dim, "Centre.");
    s.radius = g.number("radius", "Outer radius.");
    g.require(s.radius > 0, "radius", "must be > 0");
    if (s.kind == "annulus" || s.kind == "shell") {
      s.inner_radius = g.number("inner_radius", "Inner radius.");
      g.require(s.inner_radius >= 0 && s.inner_radius < s.radius, "inner_radius", "must be in [0, radius)");
    }
  }
  return s;
}

// The smallest x[0] a shape reaches.
double lowest_x(const ShapeSpec& s) {
  if (s.kind == "union") {
    double lo = std::numeric_limits<double>::infinity();
    for (const auto& part : s.parts) lo = std::min(lo, lowest_x(part));
    return lo;
  }
  if (!s.lo.empty()) return s.lo[0];
  return s.center[0] - s.radius;
}

Eos read_eos(const Section& e) {
  const std::string type = e.choice(kEosTypeKey.key, eos_type_names(), kEosTypeKey.doc);
  if (type == "mie_gruneisen") {
    // eos/Eos.hpp: P = P_H(V) + rho0 Gamma0 (e - e_H(V)) on the Hugoniot Us = c0 + s up.
    MieGruneisen m;
    m.rho0 = e.number(kEosRho0Key.key, kEosRho0Key.doc);
    e.require(m.rho0 > 0.0, kEosRho0Key.key, "must be > 0");
    m.c0 = e.number(kEosC0Key.key, kEosC0Key.doc);
    e.require(m.c0 > 0.0, kEosC0Key.key, "must be > 0");
    m.s = e.number(kEosSKey.key, kEosSKey.doc);
    e.require(m.s > 0.0, kEosSKey.key, "must be > 0");
    m.Gamma0 = e.number(kEosGamma0Key.key, kEosGamma0Key.doc);
    e.require(m.Gamma0 > 0.0, kEosGamma0Key.key, "must be > 0");
    m.P_cavitation = e.number(kEosPCavitationKey.key, 0.0, kEosPCavitationKey.doc);
    e.require(std::isfinite(m.P_cavitation), kEosPCavitationKey.key, "must be finite");
    return m;
  }
  const double gamma = e.number(kEosGammaKey.key, kEosGammaKey.doc);
  e.require(gamma > 1.0, kEosGammaKey.key, fmt::format("must be > 1, got {}", gamma));
  if (type == "polytropic") return Polytropic{gamma};
  const double Pinf = e.number(kEosPinfKey.key, 0.0, kEosPinfKey.doc);
  e.require(Pinf >= 0.0, kEosPinfKey.key, "must be >= 0");
  const double einf = e.number(kEosEinfKey.key, 0.0, kEosEinfKey.doc);
  return StiffenedGas{gamma, Pinf, einf};
}

}  // namespace

ProblemSpec read_problem_text(const std::string& path, const std::string& text,
                              const std::vector<std::string>& overrides) {
  ConfigReader reader(path, text, overrides);
  Section root(reader, &reader.root(), "");
  ProblemSpec p;
  p.path = path;
  p.text = text;

  const Section prob = root.required_table("problem");
  p.name = prob.string("name", "Problem name; default output directory is output/<name>.");
  // The name becomes a directory name: no path separators, no "." or "..", nothing unprintable.
  prob.require(!p.name.empty() && p.name != "." && p.name != ".." &&
                   std::all_of(p.name.begin(), p.name.end(),
                               [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '.'; }),
               "name", fmt::format("\"{}\" is not a plain name (letters, digits, '_', '-', '.')", p.name));
  const long dimension = prob.integer("dimension", "Spatial dimension: 1, 2 or 3.");
  prob.require(dimension >= 1 && dimension <= 3, "dimension", fmt::format("must be 1, 2 or 3, got {}", dimension));
  p.dimension = static_cast<int>(dimension);
  const int dim = p.dimension;

  const Section dom = root.required_table("domain");
  p.lo = read_vector(dom, "lo", dim, "Lower corner of the computational box.");
  p.hi = read_vector(dom, "hi", dim, "Upper corner of the computational box.");
  for (int k = 0; k < dim; ++k) dom.require(p.hi[k] > p.lo[k], "hi", "must exceed lo in every component");
  const std::string geometry =
      dom.choice("geometry", geometry_names(), "planar",
                 "planar, or radial symmetry in 1D with x = r: cylindrical or spherical (lo >= 0; a wall at r = 0).");
  p.geometry_alpha = static_cast<int>(std::find(geometry_names().begin(), geometry_names().end(), geometry) -
                                      geometry_names().begin());
  if (p.geometry_alpha != 0) {
    dom.require(dim == 1, "geometry", fmt::format("\"{}\" needs dimension = 1", geometry));
    dom.require(p.lo[0] >= 0.0, "lo", fmt::format("must be >= 0 (a radius) with geometry = \"{}\"", geometry));
  }

  const Section bnd = root.required_table("boundary");
  for (int k = 0; k < dim; ++k) {
    const std::string key = kBoundaryAxisKeys[k].key;
    const std::string doc = kBoundaryAxisKeys[k].doc;
    const toml::node* n = bnd.node(key);
    if (!n) bnd.fail(key, "missing required key");
    std::array<std::string, 2> sides;
    if (n->is_string()) {
      sides[0] = sides[1] = n->as_string()->get();
    } else if (auto* a = n->as_array(); a && a->size() == 2 && a->get(0)->is_string() && a->get(1)->is_string()) {
      sides[0] = a->get(0)->as_string()->get();
      sides[1] = a->get(1)->as_string()->get();
    } else {
      bnd.fail(key, "expected a string or an array of two strings");
    }
    for (int s = 0; s < 2; ++s) {
      const auto& names = boundary_kind_names();
      auto it = std::find(names.begin(), names.end(), sides[s]);
      if (it == names.end())
        bnd.fail(key, fmt::format("\"{}\" is not one of {}", sides[s], fmt::join(names, ", ")));
      p.boundary[k][s] = static_cast<BoundaryKind>(it - names.begin());
    }
    if ((p.boundary[k][0] == BoundaryKind::Periodic) != (p.boundary[k][1] == BoundaryKind::Periodic))
      bnd.fail(key, "periodic must apply to both sides");
    for (int s = 0; s < 2; ++s)
      if (dim > 1 && p.boundary[k][s] == BoundaryKind::Outflow)
        bnd.fail(key, fmt::format("\"{}\" sides are implemented in 1D only so far", sides[s]));
    reader.record(bnd.key_path(key), fmt::format("[\"{}\", \"{}\"]", sides[0], sides[1]), doc, false);
  }
  if (p.geometry_alpha != 0) {
    if (p.boundary[0][0] == BoundaryKind::Periodic)
      bnd.fail(kBoundaryAxisKeys[0].key, "radial geometry cannot be periodic");
    if (p.lo[0] == 0.0 && p.boundary[0][0] != BoundaryKind::Wall)
      bnd.fail(kBoundaryAxisKeys[0].key, "the axis r = 0 of a radial geometry must be a wall");
  }

  p.vacuum_pressure = bnd.number(kVacuumPressureKey.key, 0.0, kVacuumPressureKey.doc);
  p.free_surface = bnd.boolean(kFreeSurfaceKey.key, false, kFreeSurfaceKey.doc);
  if (dim == 1) {
    bnd.require(!p.free_surface, kFreeSurfaceKey.key, "is for 2D/3D; in 1D give the free side: x = [..., \"free\"]");
  } else {
    bool any_free = false;
    for (int k = 0; k < dim; ++k)
      for (int s = 0; s < 2; ++s) {
        const bool free = p.boundary[k][s] == BoundaryKind::FreeSurface;
        any_free |= free;
        const char* axis = kBoundaryAxisKeys[k].key;
        if (free && !p.free_surface)
          bnd.fail(axis, "a \"free\" side in 2D/3D needs boundary.free_surface = true (the free surface is the "
                         "fluid's boundary, not the box side)");
        if (p.free_surface && p.boundary[k][s] == BoundaryKind::Periodic)
          bnd.fail(kFreeSurfaceKey.key, fmt::format("is not implemented with periodic axes ({} is periodic)", axis));
      }
    if (p.free_surface)
      bnd.require(any_free, kFreeSurfaceKey.key,
                  "needs at least one \"free\" box side (open to vacuum; a fluid in a box walled on every side is "
                  "not supported)");
  }
  const Section part = root.required_table("particles");
  p.particles.spacing = part.number("spacing", "Lattice spacing h (nearest-neighbour distance).");
  part.require(p.particles.spacing > 0, "spacing", fmt::format("must be > 0, got {}", p.particles.spacing));
  const std::string default_lattice = dim == 1 ? "uniform" : dim == 2 ? "square" : "cubic";
  p.particles.lattice = part.choice(kLatticeKey.key, lattice_kinds(), default_lattice, kLatticeKey.doc);
  part.require(lattice_dimension(*lattice_kind_from_name(p.particles.lattice)) == dim, kLatticeKey.key, fmt::format("lattice \"{}\" does not exist in {}D", p.particles.lattice, dim));
  p.particles.perturbation = part.number("perturbation", 0.0, "Random displacement, as a fraction of spacing.");
  part.require(p.particles.perturbation >= 0 && p.particles.perturbation < 0.5, "perturbation", "must be in [0, 0.5)");
  p.particles.seed = part.integer("seed", 1, "Seed of the perturbation.");
  static const std::vector<std::string> orders{"morton", "lattice"};
  p.particles.order = part.choice("order", orders, "morton",
                                  "Storage order of the particles in 2D/3D: morton (along a Z curve, so that "
                                  "neighbours are near in memory) or lattice (as generated, x fastest). 1D keeps "
                                  "the lattice order, which is already sorted along x.");

  auto fluids = root.tables("fluid");
  if (fluids.empty()) reader.fail("fluid", nullptr, "missing required section [[fluid]]");
  for (auto& f : fluids) {
    FluidSpec fs;
    fs.name = f.string("name", f.path(), "Name of the fluid object.");
    fs.geometry = read_shape(f.required_table("geometry"), dim);
    if (p.geometry_alpha != 0) {
      const Section g = f.required_table("geometry");
      g.require(lowest_x(fs.geometry) >= 0.0, g.has("lo") ? "lo" : "shape",
                "a fluid in radial geometry must lie at r >= 0");
    }
    fs.eos = read_eos(f.required_table("eos"));
    const Section initial = f.required_table("initial");
    fs.kind = initial.choice("kind", problem_kind_names(), "Initial condition (problem generator).");
    fs.initial = find_problem_kind(fs.kind)->read(
        initial, KindInput{dim, p.geometry_alpha, fs.eos, &fs.geometry, p.free_surface, p.vacuum_pressure});
    fs.lattice = p.particles.lattice;
    fs.spacing = p.particles.spacing;
    p.fluids.push_back(std::move(fs));
  }

  for (const auto& f : p.fluids)
    bnd.require(p.vacuum_pressure >= pressure_floor(f.eos), kVacuumPressureKey.key,
                fmt::format("must not be below the pressure floor {} of fluid \"{}\"", pressure_floor(f.eos), f.name));

  const Section sch = root.required_table("scheme");
  p.scheme.method = sch.choice(kMethodKey.key, scheme_method_names(), kMethodKey.doc);
  p.scheme.limiter =
      sch.choice(kLimiterKey.key, limiter_names(), limiter_name(SweepOptions{}.limiter), kLimiterKey.doc);
  p.scheme.volume_update =
      sch.choice(kVolumeUpdateKey.key, with_kernel(volume_update_names()), "characteristic", kVolumeUpdateKey.doc);
  p.scheme.form = sch.choice(kFormKey.key, form_names(), "particle", kFormKey.doc);
  if (p.scheme.form == "conservative") {
    sch.require(p.geometry_alpha == 0, kFormKey.key, "\"conservative\" is planar only (domain.geometry = \"planar\")");
  }
  // Keys of the 2D/3D conservative form only.
  auto conservative_multid = [&](bool used, const char* key, const std::string& what) {
    if (used)
      sch.require(p.scheme.form == "conservative" && dim > 1, key,
                  what + " belongs to the conservative form in 2D and 3D (scheme.form = \"conservative\")");
  };
  conservative_multid(p.scheme.volume_update == "kernel", kVolumeUpdateKey.key, "\"kernel\"");
  p.scheme.neighbor_search =
      sch.choice(kNeighborSearchKey.key, search_method_names(), "automatic", kNeighborSearchKey.doc);
  p.scheme.wls_weight = sch.choice(kWlsWeightKey.key, weight_kind_names(), "uniform", kWlsWeightKey.doc);
  p.scheme.support = sch.number(kSupportKey.key, default_native_support(dim), kSupportKey.doc);
  sch.require(p.scheme.support >= 1.0, kSupportKey.key, "must be >= 1 (in units of spacing)");
  p.scheme.shear_dissipation = sch.number(kShearDissipationKey.key, 0.0, kShearDissipationKey.doc);
  sch.require(p.scheme.shear_dissipation >= 0.0 && p.scheme.shear_dissipation <= 2.0, kShearDissipationKey.key,
              "must be in [0, 2]");
  conservative_multid(p.scheme.shear_dissipation > 0.0, kShearDissipationKey.key, "a nonzero value");
  p.scheme.neighbor_skin = sch.number(kNeighborSkinKey.key, 0.2, kNeighborSkinKey.doc);
  sch.require(p.scheme.neighbor_skin >= 0.0 && p.scheme.neighbor_skin <= 2.0, kNeighborSkinKey.key,
              "must be in [0, 2]");
  p.scheme.surface_closure = sch.boolean(kSurfaceClosureKey.key, false, kSurfaceClosureKey.doc);
  // The particle form's reuse bounds (NativeStepper): local spacings, native stepper only (below).
  const std::pair<const KeyDoc*, double*> reuse_bounds[] = {{&kOperatorReuseKey, &p.scheme.operator_reuse},
                                                            {&kStencilReuseKey, &p.scheme.stencil_reuse}};
  for (const auto& [key, bound] : reuse_bounds) {
    *bound = sch.number(key->key, 0.0, key->doc);
    sch.require(*bound >= 0.0 && *bound <= 1.0, key->key, "must be in [0, 1] (local spacings)");
  }
  if (p.scheme.stencil_reuse > 0.0)
    sch.require(p.scheme.operator_reuse == 0.0, kStencilReuseKey.key,
                "excludes scheme.operator_reuse (keep the operators or refit them, not both)");

  const Section tim = root.required_table("time");
  p.time.integrator = tim.choice("integrator", integrator_names(), "native", "Time integrator.");
  for (const auto& [key, bound] : reuse_bounds)
    if (*bound > 0.0)
      sch.require(p.scheme.form == "particle" && p.time.integrator == "native", key->key,
                  "belongs to the particle form under the native stepper (scheme.form = \"particle\", "
                  "time.integrator = \"native\"): the other forms and ARKODE rebuild their geometry themselves");
  p.time.end_time = tim.number("end_time", "Final time.");
  tim.require(p.time.end_time > 0, "end_time", "must be > 0");
  p.time.cfl = tim.number(kCflKey.key, 0.5, kCflKey.doc);
  p.time.pair_cfl =
      tim.choice(kPairCflKey.key, pair_cfl_names(), pair_cfl_name(PairwiseOptions{}.cfl_length), kPairCflKey.doc);
  p.time.pair_step =
      tim.choice(kPairStepKey.key, pair_step_names(), pair_step_name(PairwiseOptions{}.step), kPairStepKey.doc);
  if (p.time.pair_step == "hancock" && p.scheme.form == "conservative" && dim > 1 && p.time.integrator == "native") {
    // Unlimited Beam-Warming slopes under the one-stage step grew without bound on the 2D sound
    // wave (h = 0.0125: L1(P) 1.3e-4 for an amplitude of 1e-6).
    tim.require(p.scheme.method != "beam_warming", kPairStepKey.key,
                "\"hancock\" needs limited slopes (scheme.method = \"beam_warming_limited\" or \"upwind\"): with "
                "unlimited Beam-Warming slopes the one-stage step is unstable");
  }
  p.time.dt = tim.optional_number(kDtKey.key, kDtKey.doc);
  if (p.time.dt) tim.require(*p.time.dt > 0, kDtKey.key, "must be > 0");
  p.time.max_steps = tim.integer(kMaxStepsKey.key, 10000000, kMaxStepsKey.doc);
  tim.require(p.time.max_steps > 0, kMaxStepsKey.key, "must be > 0");
  p.time.alternate_sweeps = tim.boolean(kAlternateSweepsKey.key, true, kAlternateSweepsKey.doc);
  // Under ARKODE the scheme is the method-of-lines form of the same spatial scheme: the order
  // follows the method (upwind in the conservative form: first order; otherwise 2) unless
  // scheme.order is given, and a limited method becomes the limited derivatives/reconstruction.
  const bool conservative_upwind = p.scheme.form == "conservative" && p.scheme.method == "upwind";
  p.scheme.order = sch.integer(kOrderKey.key, conservative_upwind ? 1 : 2, kOrderKey.doc);
  sch.require(p.scheme.order >= 1 && p.scheme.order <= 4, kOrderKey.key, "must be 1, 2, 3 or 4");
  p.scheme.limited = sch.boolean(kLimitedKey.key, p.scheme.method == "beam_warming_limited", kLimitedKey.doc);
  if (p.time.integrator == "arkode") {
    const std::string why = "time.integrator = \"arkode\" integrates the method-of-lines right-hand side";
    sch.require(p.scheme.form != "particle" || p.scheme.volume_update == "characteristic", kVolumeUpdateKey.key,
                why + ": the particle form advances V by its characteristic rate (volume_update = \"characteristic\")");
    FormOptions fo;
    fo.form = p.scheme.form;
    fo.order = static_cast<int>(p.scheme.order);
    fo.limited = p.scheme.limited;
    fo.kernel_volumes = p.scheme.volume_update == "kernel";
    fo.geometry_alpha = static_cast<int>(p.geometry_alpha);
    const std::string limitation = form_limitation(fo, dim);
    sch.require(limitation.empty(), sch.has(kOrderKey.key) ? kOrderKey.key : kFormKey.key, why + ": " + limitation);
  }
  const ArkodeOptions arkode;  // the integrator's own defaults
  p.time.stepper = tim.choice(kArkodeStepperKey.key, arkode_stepper_names(), arkode.stepper, kArkodeStepperKey.doc);
  p.time.table = tim.choice(kArkodeTableKey.key, arkode_table_names(), arkode.table, kArkodeTableKey.doc);
  p.time.implicit_table = tim.choice(kArkodeImplicitTableKey.key, arkode_implicit_table_names(), arkode.implicit_table,
                                     kArkodeImplicitTableKey.doc);
  p.time.linear_solver = tim.choice(kArkodeLinearSolverKey.key, arkode_linear_solver_names(), arkode.linear_solver,
                                    kArkodeLinearSolverKey.doc);
  p.time.newton_iterations = tim.integer(kArkodeNewtonIterationsKey.key, arkode.max_newton_iterations,
                                         kArkodeNewtonIterationsKey.doc);
  tim.require(p.time.newton_iterations >= 1 && p.time.newton_iterations <= 100, kArkodeNewtonIterationsKey.key,
              "must be in 1..100");
  // An implicit step is not bound by the explicit CFL limit: its steps may be many CFL bounds long.
  const bool implicit =
      p.time.integrator == "arkode" && (p.time.stepper == "ark_implicit" || p.time.stepper == "ark_imex");
  if (p.time.integrator == "arkode" && p.time.stepper == "ark_imex") {
    // The explicit half's table: the implicit table's ARK partner unless given; a pair either way.
    if (!tim.has(kArkodeTableKey.key)) {
      p.time.table = imex_partner(p.time.implicit_table);
      tim.require(!p.time.table.empty(), kArkodeImplicitTableKey.key,
                  fmt::format("\"{}\" has no explicit partner for time.stepper = \"ark_imex\" (pairs: {})",
                              p.time.implicit_table, fmt::join(arkode_imex_pairs(), ", ")));
    }
    tim.require(imex_pair(p.time.table, p.time.implicit_table), kArkodeTableKey.key,
                fmt::format("\"{}\" and \"{}\" are no ARK pair (pairs: {})", p.time.table, p.time.implicit_table,
                            fmt::join(arkode_imex_pairs(), ", ")));
  }
  if (implicit)
    tim.require(p.time.cfl > 0 && std::isfinite(p.time.cfl), kCflKey.key,
                fmt::format("must be > 0 (time.stepper = \"ark_implicit\" or \"ark_imex\"), got {}", p.time.cfl));
  else
    tim.require(p.time.cfl > 0 && p.time.cfl <= 1.0, kCflKey.key, fmt::format("must be in (0, 1], got {}", p.time.cfl));
  // The integrator options are ARKODE's: given to the native stepper they would be ignored silently.
  for (const KeyDoc* key : {&kArkodeStepperKey, &kArkodeTableKey})
    tim.require(!tim.has(key->key) || p.time.integrator == "arkode", key->key,
                "is read only with time.integrator = \"arkode\" (the native stepper has its own scheme)");
  tim.require(!tim.has(kArkodeImplicitTableKey.key) || implicit, kArkodeImplicitTableKey.key,
              "is read only with time.integrator = \"arkode\" and time.stepper = \"ark_implicit\" or \"ark_imex\"");
  tim.require(!tim.has(kArkodeLinearSolverKey.key) || implicit, kArkodeLinearSolverKey.key,
              "is read only with time.integrator = \"arkode\" and time.stepper = \"ark_implicit\" or \"ark_imex\"");
  tim.require(!tim.has(kArkodeNewtonIterationsKey.key) || implicit, kArkodeNewtonIterationsKey.key,
              "is read only with time.integrator = \"arkode\" and time.stepper = \"ark_implicit\" or \"ark_imex\"");
  p.time.rtol = tim.optional_number(kArkodeRtolKey.key, kArkodeRtolKey.doc);
  if (p.time.rtol) tim.require(*p.time.rtol > 0 && *p.time.rtol < 1, kArkodeRtolKey.key, "must be in (0, 1)");
  p.time.atol = tim.number(kArkodeAtolKey.key, arkode.atol, kArkodeAtolKey.doc);
  tim.require(p.time.atol > 0, kArkodeAtolKey.key, "must be > 0");
  p.time.controller =
      tim.choice(kArkodeControllerKey.key, arkode_controller_names(), arkode.controller, kArkodeControllerKey.doc);
  p.time.safety = tim.optional_number(kArkodeSafetyKey.key, kArkodeSafetyKey.doc);
  if (p.time.safety) tim.require(*p.time.safety > 0 && *p.time.safety <= 1, kArkodeSafetyKey.key, "must be in (0, 1]");
  p.time.growth = tim.optional_number(kArkodeGrowthKey.key, kArkodeGrowthKey.doc);
  if (p.time.growth) tim.require(*p.time.growth > 1, kArkodeGrowthKey.key, "must be > 1");
  static const std::vector<std::string> nvectors{"auto", "serial", "openmp"};
  p.time.nvector = tim.choice(kArkodeNvectorKey.key, nvectors, "auto", kArkodeNvectorKey.doc);
  tim.require(p.time.nvector != "openmp" || arkode_openmp_vector(), kArkodeNvectorKey.key,
              "this build has no OpenMP N_Vector (LPM_OPENMP off or SUNDIALS without nvecopenmp)");
  p.time.initial_dt = tim.optional_number(kArkodeInitialDtKey.key, kArkodeInitialDtKey.doc);
  if (p.time.initial_dt) tim.require(*p.time.initial_dt > 0, kArkodeInitialDtKey.key, "must be > 0");
  if (implicit && p.time.rtol) {
    const ArkodeTableInfo* info = find_arkode_implicit_table(p.time.implicit_table);
    tim.require(info && info->embedded_order > 0, kArkodeImplicitTableKey.key,
                fmt::format("\"{}\" has no embedded method: adaptive steps (rtol) need one", p.time.implicit_table));
  }
  if (p.time.integrator == "arkode" && p.time.rtol && !implicit) {
    const ArkodeTableInfo* info = find_arkode_table(p.time.table);
    tim.require(info && info->embedded_order > 0, kArkodeTableKey.key,
                fmt::format("\"{}\" has no embedded method: adaptive steps (rtol) need one", p.time.table));
  }

  const Section out = root.table("output");
  p.output.directory = out.string("directory", fmt::format("output/{}", p.name), "Output directory.");
  auto times = out.optional_numbers("times", "Snapshot times.");
  auto interval = out.optional_number("interval", "Snapshot interval (alternative to times).");
  if (times && interval) out.fail("interval", "give either times or interval, not both");
  if (times) {
    p.output.times = *times;
    for (double t : p.output.times)
      out.require(t > 0 && t <= p.time.end_time * (1 + 1e-12), "times", "every time must be in (0, end_time]");
    std::sort(p.output.times.begin(), p.output.times.end());
    for (std::size_t k = 1; k < p.output.times.size(); ++k)
      out.require(p.output.times[k] - p.output.times[k - 1] > 1e-12 * p.time.end_time, "times",
                  fmt::format("times must be distinct (found {} twice)", p.output.times[k]));
  } else if (interval) {
    out.require(*interval > 0, "interval", "must be > 0");
    out.require(p.time.end_time / *interval <= 1e6, "interval", "would give more than 10^6 snapshots");
    const long n = static_cast<long>(std::floor(p.time.end_time / *interval * (1 + 1e-12)));
    for (long i = 1; i <= n; ++i) p.output.times.push_back(std::min(i * *interval, p.time.end_time));
  }
  if (p.output.times.empty() || p.output.times.back() < p.time.end_time * (1 - 1e-12))
    p.output.times.push_back(p.time.end_time);
  p.output.fields = out.strings("fields", output_field_names(), "Fields written to snapshots.");
  for (const auto& f : p.output.fields) {
    const auto& names = output_field_names();
    if (std::find(names.begin(), names.end(), f) == names.end())
      out.fail("fields", fmt::format("unknown field \"{}\"", f));
  }
  p.output.initial_snapshot = out.boolean("initial_snapshot", true, "Write a snapshot at t = 0.");
  p.output.progress_seconds = out.number("progress_seconds", 2.0, "Seconds between progress lines (0: none).");
  out.require(p.output.progress_seconds >= 0, "progress_seconds", "must be >= 0");
  p.output.surface_every =
      out.integer("surface_every", 1,
                  "Problems with a free surface: steps between rows of DIR/surface.csv (t, mean_radius, min_radius, "
                  "max_radius of the surface particles about output.surface_center).");
  out.require(p.output.surface_every >= 1, "surface_every", "must be >= 1");
  p.output.checkpoint_every =
      out.integer("checkpoint_every", 0,
                  "Steps between checkpoints DIR/checkpoint.h5, the whole state for lpm run --restart (0: none; "
                  "a stopped run writes one anyway, and a run that writes any writes one at its end).");
  out.require(p.output.checkpoint_every >= 0, "checkpoint_every", "must be >= 0");
  p.output.checkpoint_seconds =
      out.number("checkpoint_seconds", 0.0, "Wall seconds between checkpoints DIR/checkpoint.h5 (0: none).");
  out.require(p.output.checkpoint_seconds >= 0, "checkpoint_seconds", "must be >= 0");
  if (out.has("surface_center"))
    p.output.surface_center =
        read_vector(out, "surface_center", dim,
               "Centre the surface radii of DIR/surface.csv are measured from (default: the fluid's initial centre "
               "of mass; r = 0 in radial geometry).");

  const Section ref = root.table("reference");
  p.reference.kind = ref.choice("kind", {"auto", "none", "exact", "grid"}, "auto",
                                "Reference for error norms: auto picks exact where known, else the grid solver.");
  p.reference.grid_cells = ref.integer("grid_cells", 16384, "Cells of the fine-grid reference solver.");
  ref.require(p.reference.grid_cells >= 16 && p.reference.grid_cells <= 100000000, "grid_cells",
              "must be in [16, 10^8]");

  reader.reject_unknown_keys();
  p.resolved = reader.resolved();
  return p;
}

ProblemSpec read_problem(const std::string& path, const std::vector<std::string>& overrides) {
  // A problem file is a regular file of reasonable size: a FIFO would block the read and a
  // device such as /dev/zero would never end it.
  constexpr std::uintmax_t max_bytes = 16u << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ConfigError(fmt::format("{}: cannot open problem file", path));
  if (!std::filesystem::is_regular_file(status))
    throw ConfigError(fmt::format("{}: not a regular file (a problem file is a TOML text file)", path));
  if (std::filesystem::file_size(path, ec) > max_bytes || ec)
    throw ConfigError(fmt::format("{}: larger than {} MiB: not a problem file", path, max_bytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open problem file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return read_problem_text(path, ss.str(), overrides);
}

}  // namespace lpm
