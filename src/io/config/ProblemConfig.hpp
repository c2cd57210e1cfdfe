#pragma once
// The typed, validated problem description. Dimension-agnostic: vectors have `dimension`
// entries. Produced by read_problem(); consumed by scene setup and the run driver.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eos/Eos.hpp"
#include "geometry/Box.hpp"
#include "geometry/ShapeSpec.hpp"
#include "io/config/Reader.hpp"

namespace lpm {

class ProblemKind;  // problems/Kind.hpp

struct FluidSpec {
  std::string name;
  ShapeSpec geometry;
  Eos eos;
  std::string kind;                             // fluid.initial.kind (problems/Registry.hpp)
  std::shared_ptr<const ProblemKind> initial;  // its initial state and exact solution
  std::string lattice;
  double spacing = 0.0;
};

struct ParticleSpec {
  std::string lattice;
  double spacing = 0.0;
  double perturbation = 0.0;  // fraction of spacing
  std::string order = "morton";  // storage order: "morton" (2D/3D) or "lattice"
  long seed = 1;
};

struct SchemeSpec {
  std::string method;    // upwind, beam_warming, beam_warming_frozen, beam_warming_limited
  std::string limiter;   // van_leer, mc, minmod
  std::string volume_update;  // characteristic, mass
  std::string form;           // particle, conservative
  std::string neighbor_search;  // automatic, cell_list, kd_tree
  std::string wls_weight;
  double support = 0.0;  // neighbour search radius in units of spacing
  double shear_dissipation = 0.0;  // conservative form, 2D/3D: tangential face force
  double neighbor_skin = 0.2;      // conservative form, 2D/3D: skin of the reused candidate lists (3D default 0)
  bool surface_closure = false;    // conservative form, 2D/3D: close the faces inside free surfaces
  double operator_reuse = 0.0;     // particle form, native: reuse the geometry within this many spacings
  double stencil_reuse = 0.0;      // particle form, native: keep the stencils within this many spacings, refit weights
  long order = 2;        // arkode: spatial order 1..4
  bool limited = false;  // arkode: limited upwind derivatives
};

struct TimeSpec {
  std::string integrator;  // native, arkode
  double end_time = 0.0;
  double cfl = 0.5;
  std::string pair_cfl = "distance";  // conservative form, 2D/3D: the pairs' CFL length (PairCfl)
  std::string pair_step = "ssp_rk2";  // conservative form, 2D/3D, native stepper: the time scheme (PairStep)
  std::optional<double> dt;  // fixed step; otherwise CFL
  long max_steps = 0;
  bool alternate_sweeps = true;
  // arkode (method of lines): see the keys' doc strings in ProblemConfig.cpp
  std::string stepper, table, controller, nvector;
  std::string implicit_table, linear_solver;  // stepper ark_implicit
  long newton_iterations = 3;                  // stepper ark_implicit
  std::optional<double> rtol, safety, growth, initial_dt;
  double atol = 1e-9;
};
const std::vector<std::string>& integrator_names();

struct OutputSpec {
  std::string directory;
  std::vector<double> times;  // sorted, (0, end_time]
  std::vector<std::string> fields;
  bool initial_snapshot = true;
  double progress_seconds = 2.0;
  long surface_every = 1;             // steps between rows of DIR/surface.csv
  long checkpoint_every = 0;          // steps between checkpoints (0: none)
  double checkpoint_seconds = 0.0;    // wall seconds between checkpoints (0: none)
  std::vector<double> surface_center;  // empty: the fluid's initial centre of mass (r = 0 when radial)
};
const std::vector<std::string>& output_field_names();
const std::vector<std::string>& geometry_names();  // "planar", "cylindrical", "spherical": index = alpha

struct ReferenceSpec {
  std::string kind;  // auto, none, exact, grid
  long grid_cells = 0;
};

struct ProblemSpec {
  std::string name;
  std::string path, text;
  int dimension = 1;
  std::vector<double> lo, hi;
  int geometry_alpha = 0;  // domain.geometry: 0 planar, 1 cylindrical, 2 spherical (x = r, dimension 1)
  std::array<std::array<BoundaryKind, 2>, 3> boundary{};
  double vacuum_pressure = 0.0;
  bool free_surface = false;  // boundary.free_surface (D > 1): the fluid's boundary is a free surface
  ParticleSpec particles;
  std::vector<FluidSpec> fluids;
  SchemeSpec scheme;
  TimeSpec time;
  OutputSpec output;
  ReferenceSpec reference;
  std::vector<ResolvedKey> resolved;  // every key with its value and doc, for `lpm check` and metadata
};

// Reads and validates a problem file; overrides are "section.key=value" strings.
// Throws ConfigError naming file:line:col and key.
ProblemSpec read_problem(const std::string& path, const std::vector<std::string>& overrides);
ProblemSpec read_problem_text(const std::string& path, const std::string& text, const std::vector<std::string>& overrides);

}  // namespace lpm
