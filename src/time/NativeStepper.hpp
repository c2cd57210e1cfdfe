#pragma once
// The native LP stepper: per step, neighbour lists and one-sided WLS operators are built once
// at the old positions and reused by every sweep; states advance by Strang-split directional
// sweeps (2D X(dt/2) Y(dt) X(dt/2), 3D X(dt/2) Y(dt/2) Z(dt) Y(dt/2) X(dt/2), order reversed on
// alternate steps when asked); positions move by the trapezoid rule x += dt (u^n + u^{n+1})/2.
// Radial symmetry (1D only, x = r): the geometric source of scheme/RadialSource.hpp is split
// around the sweep, S(dt/2) at r^n, X(dt), S(dt/2) at r^{n+1}, and the local spacing is m V / r^alpha.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "boundary/Images.hpp"
#include "eos/Eos.hpp"
#include "geometry/Box.hpp"
#include "geometry/KeyDoc.hpp"
#include "geometry/Stopwatch.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "particles/Particles.hpp"
#include "scheme/Conservative1D.hpp"
#include "scheme/PairwiseFlux.hpp"
#include "scheme/Sweep.hpp"
#include "wls/Operators.hpp"

namespace lpm {

// scheme.support's default, in local spacings, for every native scheme: 3.1 in 1D (order 4's
// three upwind points), kPairwiseDefaultSupport = 2.6 in 2D/3D (for the particle sweeps a
// 60-degree cone of a square lattice holds 6 points within it, one more than order 2's 5
// unknowns: wls/Options.hpp, stencil_minimum). The particle form under ARKODE needs room for
// whole stencils and raises it to its own minimum (forms/particle, default_support).
inline double default_native_support(int dim) { return dim == 1 ? 3.1 : kPairwiseDefaultSupport; }
inline constexpr KeyDoc kSupportKey{"support", "Neighbour search radius in units of spacing."};

// The keys of the native steps (time.*): the CFL number of stable_dt, a fixed step instead, the
// step limit of a run, and NativeOptions::alternate_sweeps.
inline constexpr KeyDoc kCflKey{"cfl", "CFL number: dt = cfl * l_min / max(c, |u|)."};
inline constexpr KeyDoc kDtKey{"dt", "Fixed time step (overrides cfl; must itself be stable)."};
inline constexpr KeyDoc kMaxStepsKey{"max_steps", "Stop with an error after this many steps."};
inline constexpr KeyDoc kAlternateSweepsKey{"alternate_sweeps", "Alternate the Strang sweep order between steps."};
// scheme.operator_reuse (NativeOptions::operator_reuse).
inline constexpr KeyDoc kOperatorReuseKey{
    "operator_reuse",
    "Particle form, native stepper: keep the neighbour lists, boundary images and WLS operators of a step for the "
    "next ones while no particle has moved more than this many local spacings since they were built (0: rebuild "
    "every step). Faster, other answers: errors in docs/performance.md, round 6."};
// scheme.stencil_reuse (NativeOptions::stencil_reuse).
inline constexpr KeyDoc kStencilReuseKey{
    "stencil_reuse",
    "Particle form, native stepper: keep the neighbour lists, boundary images and the WLS stencils' points of a "
    "step while no particle has moved more than this many local spacings since they were chosen, and refit only "
    "the weights at every step's positions (0: choose the stencils every step). Images move with their sources. "
    "Errors in docs/performance.md, round 7."};

struct NativeOptions {
  SchemeMethod method = SchemeMethod::BeamWarming;
  Limiter limiter = Limiter::VanLeer;
  VolumeUpdate volume = VolumeUpdate::Characteristic;
  SearchMethod search = SearchMethod::Automatic;
  WeightKind weight = WeightKind::uniform;
  double support = default_native_support(1);  // neighbour radius in local spacings (problem runs set
                                               // default_native_support(D) unless scheme.support is given)
  bool alternate_sweeps = true;
  double vacuum_pressure = 0.0;  // pressure of free-surface ghosts
  int geometry_alpha = 0;        // 0 planar, 1 cylindrical, 2 spherical (D = 1 only)
  bool kernel_volumes = false;   // 2D/3D conservative form: V from kernel sums (PairwiseOptions)
  double shear_dissipation = 0.0;  // 2D/3D conservative form: tangential face force (PairwiseOptions)
  double neighbor_skin = 0.0;      // 2D/3D conservative form: skin of the reused candidate lists (PairSearch)
  bool surface_closure = false;    // 2D/3D conservative form: close the faces inside free surfaces (PairwiseOptions)
  PairCfl pair_cfl = PairCfl::Distance;  // 2D/3D conservative form: the pairs' CFL length (pairwise_stable_dt)
  PairStep pair_step = PairStep::SspRk2;  // 2D/3D conservative form: the step's time scheme (pairwise_flux_step)
  bool conservative = false;     // flux form instead of sweeps: scheme/Conservative1D.hpp (1D), PairwiseFlux.hpp (2D, 3D)
  // Particle form: > 0 keeps the geometry of a step (neighbour lists, images, operators, l_min)
  // for the next steps while every particle is within operator_reuse local spacings (at the
  // build) of where it was at the build. The operators then act on stale positions: an error
  // of the order of the relative displacement, first order in the time between builds.
  double operator_reuse = 0.0;
  // Particle form: > 0 keeps the neighbour lists, images and stencil points of a build while every
  // particle is within stencil_reuse local spacings of where it was at the build; the weights
  // are refitted at every step's positions (images moved with their sources), so the operators
  // stay exact for the polynomials of their order and only the choice of points is old. Not
  // together with operator_reuse.
  double stencil_reuse = 0.0;
};

struct StepCounters {
  std::int64_t steps = 0;
  std::int64_t sweeps = 0;
  std::int64_t lowered_to_first_order = 0;
  std::int64_t kept_old_state = 0;
  std::int64_t operator_builds = 0;
  std::int64_t boundary_images = 0;  // images (mirrors + ghosts) at the last prepare()
  std::array<std::int64_t, 5> order_used{};  // histogram of WLS orders actually used (0..4)
  std::int64_t wls_normal_equation_fits = 0;  // all steps: fits by the normal equations
  std::int64_t wls_qr_fits = 0;               // all steps: nearly degenerate fits handed to the QR
  std::int64_t neighbor_searches = 0;  // 2D/3D flux form: steps that searched the candidates
  std::int64_t neighbor_reuses = 0;    // 2D/3D flux form: steps that filtered the kept lists (PairSearch)
  std::int64_t operator_reuses = 0;    // particle form: steps that kept the last build's geometry (operator_reuse)
  std::int64_t stencil_reuses = 0;     // particle form: steps that refitted the last build's stencils (stencil_reuse)
  std::int64_t refit_failures = 0;     // fits rank-deficient on their kept points (the step then rebuilt)
};

template <int D>
class NativeStepper {
 public:
  // Throws std::invalid_argument for radial geometry unless D = 1 and box.lo >= 0.
  NativeStepper(const Box<D>& box, const BoundaryKinds<D>& boundary, std::vector<Eos> materials,
                const NativeOptions& options);

  // Builds neighbour lists (and images) at the current positions; call before each step. With
  // operator_reuse the particle form keeps the last build's while the particles stay near it.
  void prepare(const Particles<D>& p);
  // dt = cfl * l_min / max(c, |u_k|), l_min the smallest interparticle distance (from prepare());
  // 2D/3D conservative form: cfl * min over neighbour pairs of |d_ij| / (max(c_i, c_j) + closing speed),
  // with kernel volumes or PairCfl::Spacing max(|d_ij|, (h_i + h_j) / 2) for |d_ij|
  // (pairwise_stable_dt).
  double stable_dt(const Particles<D>& p, double cfl) const;
  // Advances by dt from the neighbours of the last prepare() (the particle form builds its
  // operators here: they depend on dt, see build_operators).
  void step(Particles<D>& p, double dt);

  // Continues a run at its step `step` (a restart): the sweep order alternates with the step count.
  void resume_at(long step) { step_offset_ = step; }
  // What a restart needs besides the particles: the flux form's kernel-volume scales and the ids
  // they belong to ([scale..., id...]); with operator_reuse, the particle form's last build
  // or stencil_reuse ([dt, x..., u..., V..., h...] at the build, from which the same geometry and
  // operators are built again); empty otherwise. restore_history takes them back.
  std::vector<double> history() const;
  void restore_history(std::span<const double> data);

  const StepCounters& counters() const { return counters_; }
  // Wall seconds of prepare() and step() by component, accumulated.
  const ComponentSeconds& seconds() const { return seconds_; }
  // The neighbour search the last prepare() used (what Automatic chose); nullopt in the
  // conservative form, which needs none.
  std::optional<SearchMethod> search_used() const { return search_used_; }
  bool builds_second_order_operators() const;
  // The boundary images of the last prepare() (their `surface` lists the free-surface particles).
  const BoundaryImages<D>& images() const { return images_; }

 private:
  // The form's native time scheme, chosen once: Beam-Warming sweeps (particle form),
  // MUSCL-Hancock cells (1D conservative form), SSP-RK2 or Hancock pairwise fluxes (2D/3D
  // conservative form, PairStep).
  enum class Scheme { Sweeps, Cells1D, Pairs };
  void prepare_sweeps(const Particles<D>& p, double h_max);
  void prepare_cells_1d(const Particles<D>& p);
  void prepare_pairs(const Particles<D>& p, double h_max);
  void place_images(const Particles<D>& p, double radius);
  void step_sweeps(Particles<D>& p, double dt);
  void step_cells_1d(Particles<D>& p, double dt);
  void step_pairs(Particles<D>& p, double dt);
  void extend_fields(const Particles<D>& p, int axis);
  // refit: new weights on the kept stencils (stencil_reuse) instead of new stencils; returns the
  // fits that failed there.
  std::int64_t build_operators(const Particles<D>& p, double dt, bool refit = false);
  std::span<const Vec<D>> axis_positions(int axis);
  std::int64_t build_axis(int axis, int order, bool refit);
  void first_order_sets(int axis);
  void radial_source(Particles<D>& p, double dt);
  bool geometry_holds(const Particles<D>& p) const;
  void rebuild_restored(const Particles<D>& p);
  double reuse_bound() const { return options_.operator_reuse > 0.0 ? options_.operator_reuse : options_.stencil_reuse; }
  void follow_particles(const Particles<D>& p);

  Box<D> box_;
  BoundaryKinds<D> boundary_;
  bool has_images_ = false;
  std::vector<Eos> materials_;
  NativeOptions options_;
  Scheme scheme_ = Scheme::Sweeps;
  StepCounters counters_;
  ComponentSeconds seconds_;
  std::optional<SearchMethod> search_used_;
  // In the order of one_sided_stencils(D): x+, x-, y+, ...; built in place, storage reused.
  std::vector<WlsOperators<D>> first_, second_;
  // first_[2a], [2a + 1] hold this geometry's sets (second-order methods build them on demand).
  std::array<bool, D> first_ready_{};
  double dt_operators_ = 0.0;                    // the dt the operators were built for
  std::vector<WlsOperators<D>> axis_operators_;  // one axis's pair while building
  std::vector<std::vector<double>> velocity_;    // velocity components over the sources
  std::vector<Vec<D>> moved_;                    // sources moved by dt/2 across one axis
  OperatorBuildScratch<D> build_scratch_;
  SweepScratch scratch_;
  ConservativeScratch conservative_scratch_;
  PairwiseScratch<D> pairwise_scratch_;
  BoundaryImages<D> images_;
  NeighborSearch<D> search_;  // keeps its cell lists / tree buffers between steps
  NeighborList neighbors_;
  PairSearch<D> pair_search_;  // flux form: the candidates' search, lists reused within the skin
  std::vector<Vec<D>> sources_;           // fluid positions followed by image positions
  std::vector<double> uk_, P_, V_;        // fields over the sources
  std::vector<double> h_;                 // local spacing per fluid particle, from prepare()
  std::vector<Vec<D>> u_old_;
  std::vector<double> sorted_x_;          // conservative form: positions along x, sorted
  double l_min_ = 0.0;
  std::vector<Vec<D>> x_built_;  // operator_reuse, stencil_reuse: positions and spacings at the last build
  std::vector<double> h_built_;
  std::vector<Vec<D>> image_x_built_;  // stencil_reuse: the images' positions at the last build
  std::vector<Vec<D>> u_built_;  // operator_reuse: velocities, volumes and dt of the build
  std::vector<double> V_built_;
  double dt_built_ = 0.0;
  bool reusing_ = false;         // this step keeps the last build's geometry (and operators, or stencils)
  std::vector<double> restored_build_;  // restore_history's build, applied at the first prepare
  long step_offset_ = 0;  // steps before this stepper's first (resume_at)
};

}  // namespace lpm
