#include "time/NativeStepper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/Threads.hpp"
#include "scheme/RadialSource.hpp"

namespace lpm {

template <int D>
NativeStepper<D>::NativeStepper(const Box<D>& box, const BoundaryKinds<D>& boundary, std::vector<Eos> materials,
                                const NativeOptions& options)
    : box_(box), boundary_(boundary), materials_(std::move(materials)), options_(options) {
  for (const auto& sides : boundary_)
    for (BoundaryKind k : sides) has_images_ = has_images_ || k != BoundaryKind::Periodic;
  if (options_.geometry_alpha != 0 && (D != 1 || options_.geometry_alpha < 0 || options_.geometry_alpha > 2 ||
                                       box_.lo[0] < 0.0 || box_.periodic[0]))
    throw std::invalid_argument("radial geometry needs D = 1, alpha 1 or 2, a non-periodic box and lo >= 0");
  if (options_.conservative && options_.geometry_alpha != 0)
    throw std::invalid_argument("the conservative form is planar only");
  scheme_ = !options_.conservative ? Scheme::Sweeps : D == 1 ? Scheme::Cells1D : Scheme::Pairs;
  if (options_.operator_reuse > 0.0 && options_.stencil_reuse > 0.0)
    throw std::invalid_argument("operator_reuse and stencil_reuse exclude each other");
  pair_search_.skin = options_.neighbor_skin;
}

template <int D>
void NativeStepper<D>::extend_fields(const Particles<D>& p, int axis) {
  const std::size_t n = p.size(), m = sources_.size();
  uk_.resize(m);
  P_.resize(m);
  V_.resize(m);
  for (std::size_t i = 0; i < n; ++i) uk_[i] = p.u[i][axis];
  if (!has_images_) {
    std::copy(p.P.begin(), p.P.end(), P_.begin());
    std::copy(p.V.begin(), p.V.end(), V_.begin());
    return;
  }
  extend_velocity<D>(images_, std::span<const double>(uk_.data(), n), axis, uk_);
  extend_pressure<D>(images_, p.P, options_.vacuum_pressure, P_);
  extend_scalar<D>(images_, p.V, V_);
}

template <int D>
void NativeStepper<D>::prepare(const Particles<D>& p) {
  // The search radius follows the largest local spacing (m V)^(1/D), or m V / r^alpha in radial
  // geometry, so that rarefied regions still find their one-sided neighbours.
  h_.resize(p.size());
  double h_max = 0.0;
  const std::int64_t n_fluid = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(max : h_max) schedule(static) if (n_fluid >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n_fluid; ++i) {
    const double mV = p.m[i] * p.V[i];
    h_[i] = options_.geometry_alpha == 0 ? std::pow(mV, 1.0 / D) : radial_spacing(options_.geometry_alpha, mV, p.x[i][0]);
    h_max = std::max(h_max, h_[i]);
  }
  switch (scheme_) {
    case Scheme::Sweeps:
      if (!restored_build_.empty()) rebuild_restored(p);
      reusing_ = reuse_bound() > 0.0 && geometry_holds(p);
      if (reusing_) {
        if (options_.stencil_reuse > 0.0) follow_particles(p);
        break;
      }
      prepare_sweeps(p, h_max);
      if (reuse_bound() > 0.0) {
        x_built_ = p.x;
        h_built_ = h_;
        image_x_built_ = images_.x;
      }
      break;
    case Scheme::Cells1D: prepare_cells_1d(p); break;
    case Scheme::Pairs: prepare_pairs(p, h_max); break;
  }
}

// stencil_reuse: the kept images moved with their sources since the build (a mirror's motion is
// its source's reflected, a ghost's its source's), the sources of the fits, and l_min over the
// kept neighbour lists at the current positions (the nearest of each list, as a build takes it).
template <int D>
void NativeStepper<D>::follow_particles(const Particles<D>& p) {
  {
    const ScopedSeconds timed(seconds_.images);
    for (std::size_t k = 0; k < images_.size(); ++k) {
      const Index j = images_.source[k];
      images_.x[k] = image_x_built_[k] + reflected(images_, k, box_.displacement(x_built_[j], p.x[j]));
    }
    source_positions<D>(p.x, images_, sources_);
  }
  const ScopedSeconds timed(seconds_.neighbors);
  double l_min = std::numeric_limits<double>::infinity();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(min : l_min) schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i)
    for (const Index j : neighbors_.of(i)) l_min = std::min(l_min, box_.displacement(p.x[i], sources_[j]).norm());
  l_min_ = l_min;
}

// Whether the particles are those of the last build and every one is within reuse_bound() times
// its spacing at the build of where it was then. The displacement is absolute, so the relative
// motion of two neighbours is at most twice the bound.
template <int D>
bool NativeStepper<D>::geometry_holds(const Particles<D>& p) const {
  if (x_built_.size() != p.size() || first_.empty()) return false;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  int moved = 0;
#pragma omp parallel for reduction(max : moved) schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i)
    if (box_.displacement(x_built_[i], p.x[i]).norm() > reuse_bound() * h_built_[i]) moved = 1;
  return moved == 0;
}

// A restart's first prepare: the geometry and operators of the interrupted run's last build, made
// again from its positions, velocities, spacings and dt (history()), so that the steps which
// reused them reuse the same ones now. A build of other particles is dropped (rebuilt as usual).
template <int D>
void NativeStepper<D>::rebuild_restored(const Particles<D>& p) {
  const std::vector<double> data = std::move(restored_build_);
  restored_build_.clear();
  const std::size_t n = p.size();
  if (data.size() != 1 + n * (2 * D + 2)) return;
  Particles<D> built = p;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) {
      built.x[i][k] = data[1 + D * i + k];
      built.u[i][k] = data[1 + D * (n + i) + k];
    }
    built.V[i] = data[1 + 2 * D * n + i];  // the images' spacings (free-surface ghosts, mirrors)
  }
  h_built_.assign(data.begin() + static_cast<std::ptrdiff_t>(1 + (2 * D + 1) * n), data.end());
  prepare_sweeps(built, *std::max_element(h_built_.begin(), h_built_.end()));
  build_operators(built, data[0]);
  x_built_ = built.x;
  image_x_built_ = images_.x;
  u_built_ = built.u;
  V_built_ = built.V;
  dt_built_ = data[0];
}

// The flux form in 1D needs no neighbours or operators: only the smallest gap for the time step.
template <int D>
void NativeStepper<D>::prepare_cells_1d(const Particles<D>& p) {
  const ScopedSeconds timed(seconds_.neighbors);
  sorted_x_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) sorted_x_[i] = p.x[i][0];
  if constexpr (D == 1) l_min_ = smallest_gap_1d(sorted_x_, box_);
}

// The pairwise flux form takes the wall mirrors and the surface particles, not ghosts or outflow
// images: it closes outflow and free sides itself (scheme/PairwiseFlux.hpp). It uses pairs within
// support (h_i + h_j) / 2 only: each particle and mirror within its own support * h (so the pairs
// within support * max(h_i, h_j)). Its time step comes from these pairs (stable_dt), not from l_min.
template <int D>
void NativeStepper<D>::prepare_pairs(const Particles<D>& p, double h_max) {
  const double radius = std::min(options_.support * h_max, box_.largest_search_radius());
  place_images(p, radius);
  const ScopedSeconds timed(seconds_.neighbors);
  pairwise_candidates<D>(std::span<const Vec<D>>(sources_), p.size(), images_, h_, options_.support, radius, box_,
                         boundary_, pair_search_, neighbors_);
  counters_.neighbor_searches = pair_search_.searches;
  counters_.neighbor_reuses = pair_search_.reuses;
  search_used_ = SearchMethod::KdTree;
}

// The images of the scheme within `radius` of the boundaries (the flux form's pairwise_images, the
// sweeps' mirrors and ghosts), and sources_: the particles followed by the images.
template <int D>
void NativeStepper<D>::place_images(const Particles<D>& p, double radius) {
  if (has_images_) {
    const ScopedSeconds timed(seconds_.images);
    if (scheme_ == Scheme::Pairs)
      pairwise_images<D>(p, box_, boundary_, radius, images_);
    else
      build_images<D>(p, box_, boundary_, radius, images_);
    source_positions<D>(p.x, images_, sources_);
  } else {
    sources_.assign(p.x.begin(), p.x.end());
  }
  counters_.boundary_images = static_cast<std::int64_t>(images_.size());
}

template <int D>
void NativeStepper<D>::prepare_sweeps(const Particles<D>& p, double h_max) {
  const double radius = std::min(options_.support * h_max, box_.largest_search_radius());
  place_images(p, radius);
  const std::span<const Vec<D>> x(sources_);
  const ScopedSeconds timed(seconds_.neighbors);
  search_used_ = search_.find(x, std::span<const Vec<D>>(p.x), box_, radius, options_.search, true, neighbors_);
  double l_min = std::numeric_limits<double>::infinity();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(min : l_min) schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const auto nb = neighbors_.of(i);
    if (!nb.empty()) l_min = std::min(l_min, box_.displacement(p.x[i], x[nb[0]]).norm());
  }
  l_min_ = l_min;
}

// The operators of the sweeps, built once dt is known (at axis_positions). Second-order methods
// build their order-2 sets here and the order-1 sets (the fallback's at
// invalid states) only when a sweep of the step needs them (first_order_sets). With refit the
// stencils of the last build are kept (stencil_reuse) and only their weights are fitted again.
template <int D>
std::int64_t NativeStepper<D>::build_operators(const Particles<D>& p, double dt, bool refit) {
  const ScopedSeconds timed(seconds_.operators);
  const bool second = builds_second_order_operators();
  dt_operators_ = dt;
  first_ready_.fill(!second);
  const std::size_t sets = 2 * D;
  first_.resize(sets);
  if (second) second_.resize(sets);
  if constexpr (D > 1) {
    const std::size_t n = p.size(), m = sources_.size();
    velocity_.resize(D);
    for (int k = 0; k < D; ++k) {
      velocity_[k].resize(m);
      for (std::size_t i = 0; i < n; ++i) velocity_[k][i] = p.u[i][k];
      if (has_images_) extend_velocity<D>(images_, std::span<const double>(velocity_[k].data(), n), k, velocity_[k]);
    }
  }
  std::int64_t failed = 0;
  for (int a = 0; a < D; ++a) failed += build_axis(a, second ? 2 : 1, refit);
  if (!refit) {
    counters_.order_used = {};
    for (const auto& ops : second ? second_ : first_) {
      const auto hist = count_orders<D>(ops);
      for (int q = 0; q < 5; ++q) counters_.order_used[q] += static_cast<std::int64_t>(hist[q]);
    }
  }
  return failed;
}

// The positions axis a's operators are built at. In 2D/3D they are the sources moved by dt/2
// along the other axes (x_k + dt/2 u_k, k != a; images with their extended velocities): the
// sweeps' second-order terms are the 1D ones, which carry the deformation along their own axis
// (through V) but not the turning of the stencils by the transverse shear, -(du_k/dx_a)(df/dx_k)
// in the time derivative of df/dx_a; building the operators at the half step puts dt/2 of it
// into the first-order term. Without it Beam-Warming's error had a first-order time term (the
// Yee vortex's orders: docs/design.md, "Sweep operators at the half step").
template <int D>
std::span<const Vec<D>> NativeStepper<D>::axis_positions(int a) {
  if constexpr (D == 1) {
    return sources_;
  } else {
    const std::size_t m = sources_.size();
    moved_.resize(m);
    const double half = 0.5 * dt_operators_;
    const std::int64_t count = static_cast<std::int64_t>(m);
#pragma omp parallel for schedule(static) if (count >= kMinParallelParticles)
    for (std::int64_t i = 0; i < count; ++i) {
      moved_[i] = sources_[i];
      for (int k = 0; k < D; ++k)
        if (k != a) moved_[i][k] += half * velocity_[k][i];
    }
    return moved_;
  }
}

// Axis a's right and left sets of one order (first_ or second_ [2a], [2a + 1]), built (or, with
// refit, refitted on their kept stencils) at axis_positions(a). Returns the refits that failed.
template <int D>
std::int64_t NativeStepper<D>::build_axis(int a, int order, bool refit) {
  const std::vector<Stencil> stencils = one_sided_stencils(D);
  std::vector<WlsOptions> sets;
  for (int side = 0; side < 2; ++side) {
    WlsOptions o;
    o.weight = options_.weight;
    o.order = order;
    o.second_derivatives = order >= 2;
    o.axis_rows_only = true;  // a sweep along axis a applies only d/dx_a and d2/dx_a^2
    o.stencil = stencils[2 * a + side];
    sets.push_back(o);
  }
  std::vector<WlsOperators<D>>& into = order >= 2 ? second_ : first_;
  auto swap_in_out = [&] {
    for (int side = 0; side < 2; ++side) std::swap(into[2 * a + side], axis_operators_[side]);
  };
  const std::span<const Vec<D>> at = axis_positions(a);
  std::int64_t failed = 0;
  if (refit) {
    axis_operators_.resize(sets.size());
    swap_in_out();
    failed = refit_operator_sets<D>(at, box_, std::span<const WlsOptions>(sets), axis_operators_, build_scratch_);
  } else {
    build_operator_sets<D>(at, neighbors_, box_, std::span<const WlsOptions>(sets), axis_operators_, build_scratch_);
    counters_.operator_builds += static_cast<std::int64_t>(axis_operators_.size());
  }
  for (const auto& ops : axis_operators_) {
    counters_.wls_normal_equation_fits += ops.normal_equation_fits;
    counters_.wls_qr_fits += ops.qr_fits;
  }
  swap_in_out();
  return failed;
}

// The fallback's first-order sets of axis a, built at the geometry of the step's other operators
// (the same sources, velocities and dt, so the same sets as if built with them).
template <int D>
void NativeStepper<D>::first_order_sets(int a) {
  if (first_ready_[a]) return;
  const ScopedSeconds timed(seconds_.operators);
  build_axis(a, 1, false);
  first_ready_[a] = true;
}

template <int D>
bool NativeStepper<D>::builds_second_order_operators() const {
  return scheme_ == Scheme::Sweeps && spatial_order(options_.method) >= 2;
}

template <int D>
double NativeStepper<D>::stable_dt(const Particles<D>& p, double cfl) const {
  if (scheme_ == Scheme::Pairs)
    return pairwise_stable_dt<D>(p, materials_, box_, images_, sources_, neighbors_, h_, options_.kernel_volumes,
                                 options_.pair_cfl, cfl);
  double s_max = 0.0;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(max : s_max) schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const double c = sound_speed(materials_[p.material[i]], p.P[i], p.V[i]);
    s_max = std::max({s_max, c, p.u[i].cwiseAbs().maxCoeff()});
  }
  return cfl * l_min_ / s_max;
}

// Particles on or past the axis (r <= 0, where alpha u / r is undefined) keep their state in S;
// they are counted as kept_old_state.
template <int D>
void NativeStepper<D>::radial_source(Particles<D>& p, double dt) {
  const int alpha = options_.geometry_alpha;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.x[i][0];
    if (!(r > 0.0)) {
      ++counters_.kept_old_state;
      continue;
    }
    const RadialState s = radial_source_step(materials_[p.material[i]], RadialState{p.V[i], p.P[i]},
                                             radial_divergence(alpha, p.u[i][0], r), dt);
    p.V[i] = s.V;
    p.P[i] = s.P;
  }
}

template <int D>
void NativeStepper<D>::step(Particles<D>& p, double dt) {
  const ScopedSeconds timed(seconds_.update);
  switch (scheme_) {
    case Scheme::Sweeps: step_sweeps(p, dt); break;
    case Scheme::Cells1D: step_cells_1d(p, dt); break;
    case Scheme::Pairs: step_pairs(p, dt); break;
  }
  ++counters_.steps;
}

namespace {

ConservativeOrder conservative_order(SchemeMethod method) {
  return method == SchemeMethod::Upwind               ? ConservativeOrder::First
         : method == SchemeMethod::BeamWarmingLimited ? ConservativeOrder::Limited
                                                      : ConservativeOrder::BeamWarming;
}

}  // namespace

// MUSCL-Hancock in the mass coordinate (scheme/Conservative1D.hpp).
template <int D>
void NativeStepper<D>::step_cells_1d(Particles<D>& p, double dt) {
  if constexpr (D == 1) {
    const ConservativeCounters c = conservative_step_1d(p, materials_, box_, boundary_[0], options_.vacuum_pressure, dt,
                                                        conservative_order(options_.method), options_.limiter,
                                                        conservative_scratch_);
    counters_.lowered_to_first_order += c.lowered_to_first_order;
    counters_.kept_old_state += c.kept_old_state;
    ++counters_.sweeps;
  }
}

// SSP-RK2 or MUSCL-Hancock on the pairwise fluxes (scheme/PairwiseFlux.hpp, PairStep).
template <int D>
void NativeStepper<D>::step_pairs(Particles<D>& p, double dt) {
  const ConservativeOrder order = conservative_order(options_.method);
  PairwiseOptions o{order,          options_.limiter,        options_.support,
                    options_.vacuum_pressure, options_.kernel_volumes, options_.shear_dissipation,
                    options_.neighbor_skin,   options_.surface_closure};
  o.step = options_.pair_step;
  const ConservativeCounters c =
      pairwise_flux_step<D>(p, materials_, box_, boundary_, images_, o, neighbors_, h_, dt, pairwise_scratch_);
  counters_.lowered_to_first_order += c.lowered_to_first_order;
  counters_.kept_old_state += c.kept_old_state;
  counters_.sweeps += order == ConservativeOrder::First || o.step == PairStep::Hancock ? 1 : 2;
}

// Strang-split Beam-Warming sweeps (scheme/Sweep.hpp), positions by the trapezoid rule.
template <int D>
void NativeStepper<D>::step_sweeps(Particles<D>& p, double dt) {
  double operator_seconds = seconds_.operators;  // timed as operators, not as the update
  // Reused operators keep the last build's stencils, positions (moved half a step then) and l_min:
  // the operators' own geometry, which is what their stability depends on.
  // Refitted stencils (stencil_reuse) get new weights at this step's positions; a fit that is
  // rank-deficient on its kept points (not met in the shipped problems) makes the step choose
  // its stencils afresh: its dt came from the kept lists' l_min, which moved by at most twice the
  // bound.
  bool build = !reusing_;
  if (reusing_ && options_.stencil_reuse > 0.0) {
    const std::int64_t failed = build_operators(p, dt, true);
    counters_.refit_failures += failed;
    if (failed > 0) {
      prepare_sweeps(p, *std::max_element(h_.begin(), h_.end()));
      x_built_ = p.x;
      h_built_ = h_;
      image_x_built_ = images_.x;
      build = true;
    } else {
      ++counters_.stencil_reuses;
    }
  } else if (reusing_) {
    ++counters_.operator_reuses;
  }
  if (build) {
    build_operators(p, dt);
    if (reuse_bound() > 0.0) {
      u_built_ = p.u;
      V_built_ = p.V;
      dt_built_ = dt;
    }
  }
  const bool radial = options_.geometry_alpha != 0;
  if (radial) radial_source(p, 0.5 * dt);
  u_old_.assign(p.u.begin(), p.u.end());
  // Strang sequence of (axis, fraction of dt); reversed on odd steps when alternating.
  std::array<std::pair<int, double>, 2 * D - 1> seq;
  for (int k = 0; k < D - 1; ++k) seq[k] = {k, 0.5};
  seq[D - 1] = {D - 1, 1.0};
  for (int k = D - 2; k >= 0; --k) seq[2 * D - 2 - k] = {k, 0.5};
  if (options_.alternate_sweeps && ((step_offset_ + counters_.steps) % 2 == 1)) {
    for (auto& [axis, frac] : seq) axis = D - 1 - axis;
  }
  double extension_seconds = 0.0;  // image fields: counted as images, not as the update
  for (const auto& [axis, frac] : seq) {
    // one_sided_stencils order: set 2 axis is the right (+) side, 2 axis + 1 the left.
    const std::size_t right = 2 * static_cast<std::size_t>(axis), left = right + 1;
    AxisOperators<D> ops{&first_[left], &first_[right], nullptr, nullptr, {}};
    if (spatial_order(options_.method) >= 2) {
      ops.left2 = &second_[left];
      ops.right2 = &second_[right];
      if (!first_ready_[axis]) {
        ops.left1 = ops.right1 = nullptr;
        ops.build_first_order = [this, axis = axis, left, right](AxisOperators<D>& o) {
          first_order_sets(axis);
          o.left1 = &first_[left];
          o.right1 = &first_[right];
        };
      }
    }
    {
      const ScopedSeconds extending(extension_seconds);
      extend_fields(p, axis);
    }
    const SweepCounters c = sweep<D>(p, materials_, ops, SweepFields{uk_, P_, V_, h_}, axis, frac * dt,
                                     SweepOptions{options_.method, options_.limiter, options_.volume}, scratch_);
    counters_.lowered_to_first_order += c.lowered_to_first_order;
    counters_.kept_old_state += c.kept_old_state;
    ++counters_.sweeps;
  }
  seconds_.images += extension_seconds;
  operator_seconds = seconds_.operators - operator_seconds;  // with the fallback's sets built in the sweeps
  seconds_.update -= extension_seconds + operator_seconds;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) p.x[i] = box_.wrap(p.x[i] + 0.5 * dt * (u_old_[i] + p.u[i]));
  if (radial) radial_source(p, 0.5 * dt);
}

template <int D>
std::vector<double> NativeStepper<D>::history() const {
  if (scheme_ == Scheme::Sweeps) {
    if (reuse_bound() == 0.0 || u_built_.empty()) return {};
    const std::size_t n = x_built_.size();
    std::vector<double> h(1 + n * (2 * D + 2));
    h[0] = dt_built_;
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < D; ++k) {
        h[1 + D * i + k] = x_built_[i][k];
        h[1 + D * (n + i) + k] = u_built_[i][k];
      }
      h[1 + 2 * D * n + i] = V_built_[i];
    }
    std::copy(h_built_.begin(), h_built_.end(), h.begin() + static_cast<std::ptrdiff_t>(1 + (2 * D + 1) * n));
    return h;
  }
  const PairwiseScratch<D>& s = pairwise_scratch_;
  std::vector<double> h(s.kernel_scale.begin(), s.kernel_scale.end());
  for (const std::int64_t id : s.kernel_ids) h.push_back(static_cast<double>(id));  // ids below 2^53
  return h;
}

template <int D>
void NativeStepper<D>::restore_history(std::span<const double> data) {
  if (scheme_ == Scheme::Sweeps) {
    if (reuse_bound() == 0.0 && !data.empty())
      throw std::invalid_argument(
          "NativeStepper::restore_history: a reused build without scheme.operator_reuse or scheme.stencil_reuse");
    restored_build_.assign(data.begin(), data.end());
    return;
  }
  if (data.size() % 2 != 0) throw std::invalid_argument("NativeStepper::restore_history: an odd number of values");
  const std::size_t n = data.size() / 2;
  PairwiseScratch<D>& s = pairwise_scratch_;
  s.kernel_scale.assign(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(n));
  s.kernel_ids.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.kernel_ids[i] = static_cast<std::int64_t>(data[n + i]);
}

template class NativeStepper<1>;
template class NativeStepper<2>;
template class NativeStepper<3>;

}  // namespace lpm
