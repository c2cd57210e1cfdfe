#include "app/Run.hpp"
#include "app/Restart.hpp"
#include "app/RunDirectory.hpp"
#include "app/Stop.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>

#include <unistd.h>

#include "geometry/Threads.hpp"
#include "io/output/AtomicFile.hpp"
#include "io/output/Checkpoint.hpp"
#include "io/output/Json.hpp"
#include "io/output/Snapshot.hpp"
#include "io/output/Xdmf.hpp"
#include "reference/Conservation.hpp"
#include "reference/ErrorNorms.hpp"
#include "problems/ProblemReference.hpp"
#include "scene/Setup.hpp"
#include "forms/FormJacobian.hpp"
#include "forms/Registry.hpp"
#include "forms/particle/SemiDiscretisation.hpp"
#include "time/Arkode.hpp"
#include "time/NativeStepper.hpp"

namespace lpm {
namespace {

// The set-up of a validated problem (its scene, its reference): a failure there comes from the
// problem's values (a lattice spacing that underflows, a Riemann problem without a star state),
// so it is bad input (ConfigError, exit 2) naming the file, not an internal error. Allocation
// failures stay what they are.
template <class F>
auto set_up_or_bad_input(const ProblemSpec& spec, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: the problem cannot be set up: {}", spec.path, e.what()));
  }
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <int D>
std::vector<double> internal_energies(const Particles<D>& p, const std::vector<Eos>& materials) {
  std::vector<double> e(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) e[i] = internal_energy(materials[p.material[i]], p.P[i], p.V[i]);
  return e;
}

// First particle with a non-finite or invalid state, or -1.
template <int D>
long first_bad_particle(const Particles<D>& p, const std::vector<Eos>& materials) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!is_valid_state(materials[p.material[i]], p.P[i], p.V[i]) || !p.x[i].allFinite() || !p.u[i].allFinite())
      return static_cast<long>(i);
  }
  return -1;
}

template <int D>
JsonValue error_json(const ProblemSpec& spec, const Particles<D>& p, double t, std::string& reference_name) {
  const auto ref = make_reference<D>(spec, t);
  if (!ref) return JsonValue();
  reference_name = ref->name;
  const std::size_t n = p.size();
  std::vector<double> w(n), rho(n), rho_ex(n), P_ex(n), u(n), u_ex(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ReferenceState<D> s = ref->at(p.x[i]);
    w[i] = p.m[i] * p.V[i];  // particle volume: L1 and L2 are volume integrals
    rho[i] = 1.0 / p.V[i];
    rho_ex[i] = s.density;
    P_ex[i] = s.pressure;
    // Velocity error: the magnitude of the difference vector, against zero.
    u[i] = (p.u[i] - s.velocity).norm();
    u_ex[i] = 0.0;
  }
  auto norms = [](const ErrorNorms& e) {
    JsonValue o = JsonValue::object();
    o["L1"] = e.L1;
    o["L2"] = e.L2;
    o["Linf"] = e.Linf;
    return o;
  };
  JsonValue out = JsonValue::object();
  out["pressure"] = norms(error_norms(std::span<const double>(p.P), P_ex, w));
  out["density"] = norms(error_norms(std::span<const double>(rho), rho_ex, w));
  out["velocity"] = norms(error_norms(std::span<const double>(u), u_ex, w));
  return out;
}

// Whether every number in v is finite (null, from a non-finite double, counts as not).
bool all_finite(const JsonValue& v) {
  return std::visit(
      [](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) return std::isfinite(x);
        else if constexpr (std::is_same_v<T, std::nullptr_t>) return false;
        else if constexpr (std::is_same_v<T, JsonValue::Array>) return std::all_of(x.begin(), x.end(), all_finite);
        else if constexpr (std::is_same_v<T, JsonValue::Object>)
          return std::all_of(x.begin(), x.end(), [](const auto& kv) { return all_finite(kv.second); });
        else return true;
      },
      v.variant());
}

std::string format_eta(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 120) return fmt::format("{:.0f}s", s);
  if (s < 7200) return fmt::format("{:.1f}min", s / 60);
  return fmt::format("{:.1f}h", s / 3600);
}

// One entry of summary.json's "components": whether the run used it, what it was, wall seconds.
struct Component {
  std::string name;
  bool active = false;
  std::string what;
  double seconds = 0.0;
};

// What a time loop reports to the summary.
struct LoopTotals {
  double t = 0.0;
  long steps = 0;      // since t = 0 (a restarted run counts its checkpoint's)
  long steps_run = 0;  // by this process
  std::int64_t rhs_evaluations = 0, rejected_steps = 0, lowered_to_first_order = 0, kept_old_state = 0;
  std::string failure;
  std::string interrupted;  // why the run stopped early on request (app/Stop.hpp), or empty
  double loop_seconds = 0.0;                            // time in the step loop, for particle updates/s
  std::vector<std::pair<std::string, double>> timings;  // seconds per component of the loop
  JsonValue extra = JsonValue::object();                // integrator-specific statistics for summary.json
  std::vector<Component> components;                   // summary.json "components", in order
};

// The boundary images a scene needs: mirrors for walls, ghosts for free surfaces ("" if none).
template <int D>
std::string image_kinds(const BoundaryKinds<D>& kinds) {
  bool walls = false, surfaces = false;
  for (const auto& sides : kinds)
    for (const BoundaryKind k : sides) {
      walls = walls || k == BoundaryKind::Wall;
      surfaces = surfaces || k == BoundaryKind::FreeSurface;
    }
  if (walls && surfaces) return "wall mirrors and free-surface ghosts";
  return walls ? "wall mirrors" : surfaces ? "free-surface ghosts" : "";
}

// images, neighbours, operators and the update from a stepper's ComponentSeconds.
// The conservative form treats its ends itself: pass uses_images = false.
template <int D>
void add_components(LoopTotals& tot, const BoundaryKinds<D>& kinds, bool uses_images, const ComponentSeconds& s,
                    std::optional<SearchMethod> search, const std::string& operators, const std::string& update) {
  const std::string images = image_kinds<D>(kinds);
  const bool imaged = uses_images && !images.empty();
  tot.components.push_back({"images", imaged, imaged ? images : "none", s.images});
  tot.components.push_back({"neighbors", true, search ? search_method_name(*search) : "sorted positions", s.neighbors});
  tot.components.push_back({"operators", !operators.empty(), operators.empty() ? "none" : operators, s.operators});
  tot.components.push_back({"update", true, update, s.update});
}

// Snapshots, the XDMF series and the run metadata of one output directory.
template <int D>
class RunOutput {
 public:
  // `earlier`: the snapshots a restarted run wrote before its checkpoint.
  RunOutput(const ProblemSpec& spec, const std::filesystem::path& dir, const std::vector<Eos>& materials,
            std::vector<SnapshotRecord> earlier)
      : spec_(spec), dir_(dir), materials_(materials), series_(created(dir), std::move(earlier)),
        index_(static_cast<int>(series_.records().size())) {
    meta_.problem_text = spec.text;
    meta_.problem_path = spec.path;
    meta_.code_version = code_version();
    meta_.git_revision = git_revision();
    meta_.library_versions = library_versions();
    for (const auto& k : spec.resolved) meta_.scheme_parameters.emplace_back(k.path, k.value);
  }
  // Writes a snapshot file outside the series (e.g. last_good.h5).
  SnapshotRecord write(const Particles<D>& p, double t, long step, const std::filesystem::path& file) {
    const auto t0 = Clock::now();
    SnapshotRecord rec =
        write_snapshot<D>(file, p, internal_energies(p, materials_), t, step, index_, meta_, spec_.output.fields);
    seconds_ += seconds_since(t0);
    return rec;
  }
  // The next snapshot of the series, listed in snapshots.xmf.
  void snapshot(const Particles<D>& p, double t, long step) {
    SnapshotRecord rec = write(p, t, step, dir_ / snapshot_file_name(index_));
    const auto t0 = Clock::now();
    series_.add(std::move(rec));
    seconds_ += seconds_since(t0);
    ++index_;
  }
  // DIR/checkpoint.h5 at this state; `state` without its series, which is filled in here.
  void checkpoint(const Particles<D>& p, CheckpointState state) {
    const auto t0 = Clock::now();
    state.snapshots = series_.records();
    last_checkpoint_ = {state.time, state.step};
    write_checkpoint<D>(dir_ / "checkpoint.h5", p, state, meta_);
    ++checkpoints_;
    seconds_ += seconds_since(t0);
  }
  // Checkpoints written, and the time and step of the last.
  int checkpoints() const { return checkpoints_; }
  std::pair<double, long> last_checkpoint() const { return last_checkpoint_; }
  const std::filesystem::path& dir() const { return dir_; }
  int snapshots() const { return index_; }
  double seconds() const { return seconds_; }

 private:
  static std::filesystem::path created(const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir);
    return dir;
  }
  const ProblemSpec& spec_;
  std::filesystem::path dir_;
  const std::vector<Eos>& materials_;
  RunMetadata meta_;
  XdmfSeries series_;
  int index_ = 0;
  double seconds_ = 0.0;
  int checkpoints_ = 0;
  std::pair<double, long> last_checkpoint_{0.0, 0};
};

// When checkpoints are due: every output.checkpoint_every steps (counted from t = 0, so that a
// restarted run keeps the schedule) or output.checkpoint_seconds of wall time since the last.
class CheckpointSchedule {
 public:
  explicit CheckpointSchedule(const OutputSpec& o) : every_(o.checkpoint_every), seconds_(o.checkpoint_seconds) {}
  bool enabled() const { return every_ > 0 || seconds_ > 0; }
  bool due(long step) const {
    return (every_ > 0 && step % every_ == 0) || (seconds_ > 0 && seconds_since(last_) >= seconds_);
  }
  void written() { last_ = Clock::now(); }

 private:
  long every_;
  double seconds_;
  Clock::time_point last_ = Clock::now();
};

// The progress line, at most every output.progress_seconds.
class Progress {
 public:
  Progress(double every, double t_end) : every_(every), t_end_(t_end) {}
  void report(long step, double t, double dt) {
    if (every_ <= 0 || seconds_since(last_) < every_) return;
    last_ = Clock::now();
    const double elapsed = seconds_since(start_);
    std::fprintf(stderr, "step %ld  t = %.6g  dt = %.3g  ETA %s\n", step, t, dt,
                 format_eta(elapsed * (t_end_ - t) / std::max(t, 1e-300)).c_str());
  }

 private:
  double every_, t_end_;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now();
};

// The particle whose state moved most in a step, in acoustic units (|du| / c + |dP| / (rho c^2)):
// where a step beyond the stability limit shows first.
template <int D>
std::size_t most_changed_particle(const Particles<D>& before, const Particles<D>& after, const std::vector<Eos>& materials) {
  std::size_t worst = 0;
  double largest = -1.0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    const double c = sound_speed(materials[before.material[i]], before.P[i], before.V[i]);
    const double change = (after.u[i] - before.u[i]).norm() / c + std::abs(after.P[i] - before.P[i]) * before.V[i] / (c * c);
    if (!(change <= largest)) largest = change, worst = i;  // a NaN change wins
  }
  return worst;
}

std::string particle_state(std::size_t i, std::int64_t id, double P, double V, double speed, std::span<const double> x) {
  return fmt::format("particle {} (id {}) has P = {:.6g}, V = {:.6g}, |u| = {:.6g}, x = ({})", i, id, P, V, speed,
                     fmt::join(x, ", "));
}

template <int D>
std::string bad_particle_message(const Particles<D>& p, std::size_t i, long step, double t) {
  return fmt::format("unstable at step {}, t = {:.9g}: {}", step, t,
                     particle_state(i, p.id[i], p.P[i], p.V[i], p.u[i].norm(), {p.x[i].data(), D}));
}

// A CSV file written row by row, each row flushed (a killed run leaves whole rows). A restarted
// run (resumed_at > 0) keeps the rows before its time and appends; otherwise the file is new.
class CsvRows {
 public:
  CsvRows() = default;
  CsvRows(const std::filesystem::path& file, const char* header, double resumed_at) {
    if (resumed_at > 0) keep_rows_before(file, resumed_at);
    file_ = std::fopen(file.c_str(), resumed_at > 0 && std::filesystem::exists(file) ? "a" : "w");
    if (!file_) throw std::runtime_error(fmt::format("cannot write {}", file.string()));
    if (std::ftell(file_) == 0) std::fprintf(file_, "%s\n", header);
  }
  ~CsvRows() {
    if (file_) std::fclose(file_);
  }
  CsvRows(const CsvRows&) = delete;
  CsvRows& operator=(const CsvRows&) = delete;
  CsvRows& operator=(CsvRows&& other) noexcept {
    std::swap(file_, other.file_);
    return *this;
  }
  bool open() const { return file_ != nullptr; }
  void row(const std::string& text) {
    std::fputs(text.c_str(), file_);
    std::fputc('\n', file_);
    std::fflush(file_);
  }

 private:
  std::FILE* file_ = nullptr;
};

// DIR/surface.csv for problems with a free surface: per recorded step the distance of the surface
// particles (those the boundary images found at the free surface) from the centre.
template <int D>
class SurfaceSeries {
 public:
  // The centre is the initial one: from the particles at t = 0, or a restart's checkpoint
  // (`start.time` > 0), whose surface.csv keeps its rows before that time.
  SurfaceSeries(const ProblemSpec& spec, const Particles<D>& p, const std::filesystem::path& dir,
                CheckpointState& start)
      : every_(spec.output.surface_every) {
    bool free = false;
    for (int k = 0; k < D; ++k) free |= spec.boundary[k][0] == BoundaryKind::FreeSurface || spec.boundary[k][1] == BoundaryKind::FreeSurface;
    if (!free) return;
    const bool resumed = start.step > 0;
    if (!spec.output.surface_center.empty()) {
      center_ = to_vec<D>(spec.output.surface_center);
    } else if (resumed) {
      for (int k = 0; k < D; ++k) center_[k] = start.surface_center[k];
    } else if (spec.geometry_alpha == 0) {
      double mass = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i) center_ += p.m[i] * p.x[i], mass += p.m[i];
      center_ /= mass;
    }
    for (int k = 0; k < D; ++k) start.surface_center[k] = center_[k];
    rows_ = CsvRows(dir / "surface.csv", "t,mean_radius,min_radius,max_radius,particles", resumed ? start.time : 0.0);
  }

  bool active() const { return rows_.open(); }
  bool due(long step) const { return rows_.open() && step % every_ == 0; }
  void record(double t, const Particles<D>& p, const std::vector<Index>& surface) {
    if (!rows_.open() || surface.empty()) return;
    double sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (Index i : surface) {
      const double r = (p.x[i] - center_).norm();
      sum += r, lo = std::min(lo, r), hi = std::max(hi, r);
    }
    rows_.row(fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{}", t, sum / double(surface.size()), lo, hi, surface.size()));
  }

 private:
  long every_;
  Vec<D> center_ = Vec<D>::Zero();
  CsvRows rows_;
};

// The first output time after t (a restart at an output time has written that one).
std::size_t next_output_after(const ProblemSpec& spec, double t) {
  const auto& times = spec.output.times;
  return static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
}

// The native LP stepper: CFL (or fixed) steps, shortened to land on output times. Starts from
// `start` (t = 0, or a restart's checkpoint), which the checkpoints it writes copy.
template <int D>
LoopTotals native_loop(const ProblemSpec& spec, Scene<D>& scene, RunOutput<D>& out, StopConditions& stop,
                       CheckpointState start) {
  NativeStepper<D> stepper(scene.box, scene.boundary, scene.materials, native_options(spec));
  Particles<D>& p = scene.particles;
  LoopTotals tot;
  Progress progress(spec.output.progress_seconds, spec.time.end_time);
  const double t_end = spec.time.end_time;
  double& t = tot.t;
  t = start.time;
  long step = start.step;
  stepper.resume_at(step);
  if (!start.history.empty()) stepper.restore_history(start.history);
  double t_prepare = 0.0, t_step = 0.0;
  Particles<D> last_good;
  double t_last_good = 0.0;
  long step_last_good = 0;
  bool unstable = false;
  SurfaceSeries<D> surface(spec, p, out.dir(), start);
  CheckpointSchedule schedule(spec.output);
  double dt_last = start.dt;
  auto checkpoint = [&] {
    CheckpointState c = start;
    c.time = t, c.step = step, c.dt = dt_last;
    c.rhs_evaluations = start.rhs_evaluations + stepper.counters().sweeps;
    c.history = stepper.history();
    out.checkpoint(p, c);
    schedule.written();
  };
  for (std::size_t next_output = next_output_after(spec, t); next_output < spec.output.times.size();) {
    if (step >= spec.time.max_steps) {  // a valid state: --restart with a larger time.max_steps continues it
      tot.failure = fmt::format("reached time.max_steps = {} at t = {:.6g}", spec.time.max_steps, t);
      checkpoint();
      break;
    }
    auto t0 = Clock::now();
    stepper.prepare(p);
    t_prepare += seconds_since(t0);
    if (surface.due(step)) surface.record(t, p, stepper.images().surface);
    double dt = spec.time.dt ? *spec.time.dt : stepper.stable_dt(p, spec.time.cfl);
    const double t_target = spec.output.times[next_output];
    bool lands = false;
    if (t + dt >= t_target * (1 - 1e-14)) {
      dt = t_target - t;
      lands = true;
    } else if (t + 1.5 * dt > t_target) {
      dt = 0.5 * (t_target - t);  // avoid a sliver step before the output time
    }
    if (!(dt > 0) || !std::isfinite(dt) || dt < 1e-14 * t_end) {
      tot.failure = fmt::format("time step collapsed: dt = {:.3g} at step {}, t = {:.9g}", dt, step, t);
      break;
    }
    last_good = p;
    t_last_good = t;
    step_last_good = step;
    const std::int64_t kept_before = stepper.counters().kept_old_state;
    t0 = Clock::now();
    const double operators_before = stepper.seconds().operators;  // built in step(), once dt is known
    stepper.step(p, dt);
    const double operators = stepper.seconds().operators - operators_before;
    t_step += seconds_since(t0) - operators;
    t_prepare += operators;
    t = lands ? t_target : t + dt;
    dt_last = dt;
    ++step;
    if (const long bad = first_bad_particle(p, scene.materials); bad >= 0) {
      unstable = true;
      tot.failure = bad_particle_message(p, static_cast<std::size_t>(bad), step, t);
      break;
    }
    // A particle whose update is invalid even at first order keeps its old state, so the state
    // stays valid but is no longer a solution (a step beyond the stability limit grows without
    // bound behind this fallback, up to P ~ 1e299): the run stops instead of writing it.
    if (const std::int64_t kept = stepper.counters().kept_old_state - kept_before; kept > 0) {
      unstable = true;
      tot.failure = fmt::format("{} (most changed in the step; {} particle update(s) invalid even at first order, old state kept)",
                                bad_particle_message(p, most_changed_particle(last_good, p, scene.materials), step, t), kept);
      break;
    }
    if (lands) {
      out.snapshot(p, t, step);
      ++next_output;
    }
    progress.report(step, t, dt);
    if (auto why = stop.reason(); why && next_output < spec.output.times.size()) {
      tot.interrupted = *why;
      if (!lands) out.snapshot(p, t, step);
      checkpoint();
      break;
    }
    if (schedule.enabled() && (schedule.due(step) || next_output == spec.output.times.size())) checkpoint();
  }
  if (surface.active() && tot.failure.empty()) {  // the final state's row (surface found afresh)
    const auto t0 = Clock::now();
    stepper.prepare(p);
    t_prepare += seconds_since(t0);
    surface.record(t, p, stepper.images().surface);
  }
  // The last good state: the one before the step that went unstable, or the current one when the
  // run stopped for another reason (max_steps, collapsing dt), the initial state at step 0 too.
  if (!tot.failure.empty()) {
    if (unstable)
      out.write(last_good, t_last_good, step_last_good, out.dir() / "last_good.h5");
    else
      out.write(p, t, step, out.dir() / "last_good.h5");
  }
  const StepCounters& c = stepper.counters();
  tot.steps = step;
  tot.steps_run = step - start.step;
  tot.rhs_evaluations = start.rhs_evaluations + c.sweeps;
  tot.lowered_to_first_order = c.lowered_to_first_order;
  tot.kept_old_state = c.kept_old_state;
  tot.loop_seconds = t_prepare + t_step;
  tot.timings = {{"neighbors_and_operators", t_prepare}, {"sweeps", t_step}};
  const bool conservative = spec.scheme.form == "conservative";
  const std::string operators = conservative ? ""
                                : stepper.builds_second_order_operators() ? "one-sided WLS, orders 1 and 2"
                                                                          : "one-sided WLS, order 1";
  const std::string update = !conservative ? fmt::format("{} Strang-split sweeps per step", 2 * D - 1)
                             : D == 1       ? "flux form with a Lagrangian Riemann solver"
                             : pair_step_from_name(spec.time.pair_step) == PairStep::Hancock
                                 ? "pairwise fluxes through WLS faces, Lagrangian Riemann solver, MUSCL-Hancock"
                                 : "pairwise fluxes through WLS faces, Lagrangian Riemann solver, SSP-RK2";
  // The 1D flux form treats its ends itself; the 2D/3D one mirrors walls and finds surface particles.
  add_components<D>(tot, scene.boundary, !conservative || D > 1, stepper.seconds(), stepper.search_used(), operators,
                    update);
  if (spec.geometry_alpha != 0) tot.components.push_back({"radial_source", true, "exact isentropic step (timed in update)", 0.0});
  JsonValue orders = JsonValue::array();
  for (auto q : c.order_used) orders.push_back(static_cast<std::int64_t>(q));
  tot.extra["wls_order_used_last_step"] = orders;
  JsonValue fits = JsonValue::object();
  fits["normal_equations"] = c.wls_normal_equation_fits;
  fits["qr_fallbacks"] = c.wls_qr_fits;
  tot.extra["wls_fits"] = fits;
  if (!conservative) {
    JsonValue reuse = JsonValue::object();
    reuse["bound"] = spec.scheme.operator_reuse;
    reuse["reused_steps"] = c.operator_reuses;
    tot.extra["operator_reuse"] = reuse;
    JsonValue stencils = JsonValue::object();
    stencils["bound"] = spec.scheme.stencil_reuse;
    stencils["reused_steps"] = c.stencil_reuses;
    stencils["refit_failures"] = c.refit_failures;
    tot.extra["stencil_reuse"] = stencils;
  }
  if (conservative && D > 1) {
    JsonValue lists = JsonValue::object();
    lists["skin"] = spec.scheme.neighbor_skin;
    lists["searches"] = c.neighbor_searches;
    lists["reused"] = c.neighbor_reuses;
    tot.extra["neighbor_lists"] = lists;
  }
  return tot;
}

ArkodeOptions arkode_options(const ProblemSpec& spec, std::size_t state_size) {
  ArkodeOptions o;
  o.stepper = spec.time.stepper;
  o.table = spec.time.table;
  o.implicit_table = spec.time.implicit_table;
  o.linear_solver = spec.time.linear_solver;
  o.max_newton_iterations = static_cast<int>(spec.time.newton_iterations);
  o.fixed_dt = spec.time.dt;
  o.cfl_fixed = !spec.time.dt && !spec.time.rtol;
  if (spec.time.rtol) o.rtol = *spec.time.rtol;
  o.atol = spec.time.atol;
  o.controller = spec.time.controller;
  o.safety = spec.time.safety;
  o.growth = spec.time.growth;
  o.initial_dt = spec.time.initial_dt;
  o.max_steps = spec.time.max_steps;
  const bool adaptive = !o.fixed_dt && !o.cfl_fixed;
  // Every vector operation is a parallel region: with fewer values than this its fork and join
  // cost more than the loop (the 300-particle pulse on 2 threads: 17 s in ARKODE, 0.1 s serial).
  constexpr std::size_t min_parallel_values = 100000;
  const bool large = state_size >= min_parallel_values;
  if (arkode_openmp_vector() && (spec.time.nvector == "openmp" || (spec.time.nvector == "auto" && !adaptive && large)))
    o.vector_threads = max_threads();
  return o;
}

// Method of lines: the problem's form (src/forms) integrated by ARKODE, landing exactly on every
// output time. The dt history goes to DIR/dt_history.csv.
template <int D>
LoopTotals arkode_loop(const ProblemSpec& spec, Scene<D>& scene, RunOutput<D>& out, StopConditions& stop,
                       const CheckpointState& start) {
  Particles<D>& p = scene.particles;
  const std::unique_ptr<Form<D>> form = make_form<D>(form_options(spec), scene.box, scene.boundary, scene.materials, p);
  Form<D>& sd = *form;
  std::vector<double> y(sd.state_size());
  sd.pack(p, y);
  if (start.step > 0) {  // a restart: the integrator's own state and the form's history
    if (start.ode_state.size() != y.size())
      throw ConfigError(fmt::format("--restart: the checkpoint's ARKODE state has {} values, this problem's {}",
                                    start.ode_state.size(), y.size()));
    y = start.ode_state;
    sd.restore_history(start.history);
  }
  LoopTotals tot;
  Progress progress(spec.output.progress_seconds, spec.time.end_time);
  long begun = 0;
  double t_begun = 0.0;
  OdeSystem sys;
  sys.size = y.size();
  // A form reports an internal error by -1 and its message; thrown here, ARKODE's failure names it.
  sys.rhs = [&sd](double t, std::span<const double> state, std::span<double> rate) {
    const int status = sd.rhs(t, state, rate);
    if (status < 0) throw std::runtime_error(sd.last_error());
    return status;
  };
  if (!spec.time.dt)
    sys.stable_dt = [&sd, &spec](double, std::span<const double> state) { return sd.stable_dt(state, spec.time.cfl); };
  sys.check_state = [&sd](double, std::span<const double> state) {
    return static_cast<int>(std::min<std::size_t>(sd.count_invalid(state), INT_MAX));
  };
  sys.stop_requested = [&] {
    if (auto why = stop.reason()) {
      tot.interrupted = *why;
      return true;
    }
    return false;
  };
  sys.begin_step = [&](double t, std::span<const double> state) {
    sd.begin_step(state);
    progress.report(begun++, t, t - t_begun);
    t_begun = t;
  };
  const bool implicit = spec.time.stepper == "ark_implicit" || spec.time.stepper == "ark_imex";
  // ark_imex: the positions' rates (x' = u, or the pairwise form's face-corrected motion; the
  // first n D values of every form) explicit, the acoustic exchange (V, u, E or P) implicit.
  if (spec.time.stepper == "ark_imex") {
    sys.explicit_part.assign(y.size(), 0);
    std::fill(sys.explicit_part.begin(), sys.explicit_part.begin() + sd.particle_count() * D, 1);
  }
  double h_min = std::numeric_limits<double>::infinity(), c_max = 0.0;  // the FD increments' scales
  for (std::size_t i = 0; i < p.size(); ++i) {
    h_min = std::min(h_min, std::pow(p.m[i] * p.V[i], 1.0 / D));
    c_max = std::max(c_max, sound_speed(scene.materials[p.material[i]], p.P[i], p.V[i]));
  }
  FormJacobian<D> jac(sd, h_min, c_max);
  if (implicit && spec.time.linear_solver == "klu") {
    sys.jacobian_pattern = [&jac](double, std::span<const double>) -> const SparsePattern& { return jac.pattern(); };
    sys.jacobian = [&jac](double, std::span<const double> state, std::span<const double> fy, const SparsePattern&,
                          std::span<double> values) { return jac.evaluate(state, fy, values); };
  }
  // Checkpoints at accepted steps inside an output interval: at a step that lands on an output
  // time ARKODE returns its interpolated state there, which a restart would continue from in
  // place of the integrator's own, so a checkpoint due there waits for the next step.
  CheckpointSchedule schedule(spec.output);
  double t_target = 0.0;
  bool pending = false;
  Particles<D> saved;
  const ArkodeIntegrator* running = nullptr;
  // DIR/checkpoint.h5 at `state` (y: ode_state) and time t, with the integrator's counts now.
  auto checkpoint = [&](const Particles<D>& state, std::span<const double> ode_state, double t) {
    const ArkodeStats& st = running->stats();
    CheckpointState c = start;
    c.ode_state.assign(ode_state.begin(), ode_state.end());
    c.history = sd.history();
    c.time = t, c.step = start.step + st.steps, c.dt = st.history.empty() ? start.dt : st.history.back().dt;
    c.rhs_evaluations = start.rhs_evaluations + st.rhs_evaluations;
    c.rejected_steps = start.rejected_steps + st.attempts - st.steps;
    out.checkpoint(state, c);
    schedule.written();
    pending = false;
  };
  // DIR/dt_history.csv, a row per accepted step as it is taken (a restart keeps the earlier rows).
  CsvRows history(out.dir() / "dt_history.csv", "t,dt,failed_attempts,stability_limited",
                  start.step > 0 ? start.time : 0.0);
  sys.accepted_step = [&](long steps, double t, double, std::span<const double> state) {
    if (!running->stats().history.empty()) {
      const DtRecord& h = running->stats().history.back();
      history.row(fmt::format("{:.17g},{:.17g},{},{}", h.t, h.dt, h.failed_attempts, h.stability_limited ? 1 : 0));
    }
    if (!schedule.enabled()) return;
    pending = pending || schedule.due(start.step + steps);
    if (!pending || t >= t_target) return;
    saved = p;
    sd.unpack(state, saved);
    checkpoint(saved, state, t);
  };
  const auto t_loop = Clock::now();
  const double output_before = out.seconds();
  ArkodeOptions options = arkode_options(spec, y.size());
  options.max_steps = std::max(1L, options.max_steps - start.step);
  const bool adaptive = !options.fixed_dt && !options.cfl_fixed;
  if (adaptive && start.step > 0 && !options.initial_dt && start.dt > 0) options.initial_dt = start.dt;
  ArkodeIntegrator integrator(std::move(sys), y, start.time, options);
  running = &integrator;
  for (std::size_t k = next_output_after(spec, start.time); k < spec.output.times.size(); ++k) {
    t_target = spec.output.times[k];
    const EvolveResult r = integrator.evolve_to(t_target, y);
    sd.unpack(y, p);
    tot.t = r.t;
    const long steps = start.step + integrator.stats().steps;
    if (!r.ok()) {
      const bool out_of_steps = r.flag_name == "ARK_TOO_MUCH_WORK";
      tot.failure = out_of_steps
                        ? fmt::format("reached time.max_steps = {} at t = {:.6g}", spec.time.max_steps, r.t)
                        : fmt::format("ARKODE stopped at t = {:.9g} after {} steps: {} ({})", r.t, steps, r.message,
                                      r.flag_name);
      if (const auto& bad = sd.last_invalid())
        tot.failure += "; in the last refused state " +
                       particle_state(bad->index, bad->id, bad->P, bad->V, bad->speed, {bad->x.data(), D});
      out.write(p, r.t, steps, out.dir() / "last_good.h5");  // y holds the last accepted state
      if (out_of_steps) checkpoint(p, y, r.t);  // a valid state: --restart with a larger time.max_steps continues it
      break;
    }
    if (const long bad = first_bad_particle(p, scene.materials); bad >= 0) {
      tot.failure = bad_particle_message(p, static_cast<std::size_t>(bad), steps, r.t);
      break;
    }
    if (r.interrupted && r.t < t_target) {
      out.snapshot(p, r.t, steps);
      checkpoint(p, y, r.t);
      break;
    }
    out.snapshot(p, t_target, steps);
    if (schedule.enabled() && k + 1 == spec.output.times.size()) checkpoint(p, y, t_target);
  }
  tot.loop_seconds = seconds_since(t_loop) - (out.seconds() - output_before);
  const ArkodeStats& st = integrator.stats();
  const FormCounters& mc = sd.counters();
  tot.steps = start.step + st.steps;
  tot.steps_run = st.steps;
  tot.rhs_evaluations = start.rhs_evaluations + st.rhs_evaluations;
  tot.rejected_steps = start.rejected_steps + st.attempts - st.steps;
  tot.timings = {{"integrator_and_rhs", tot.loop_seconds}};
  const ComponentSeconds& cs = sd.seconds();
  add_components<D>(tot, scene.boundary, true, cs, sd.search_used(),
                    spec.scheme.form == "particle" ? fmt::format("WLS order {}", spec.scheme.order) : "", sd.description());
  tot.components.push_back({"integrator", true,
                            implicit ? fmt::format("{} {}{}, Newton with {}, N_Vector {}", spec.time.stepper,
                                                   spec.time.implicit_table,
                                                   spec.time.stepper == "ark_imex" ? " + " + spec.time.table : "",
                                                   spec.time.linear_solver,
                                                   options.vector_threads > 1 ? "openmp" : "serial")
                                     : fmt::format("{} {}, N_Vector {}", spec.time.stepper, spec.time.table,
                                                   options.vector_threads > 1 ? "openmp" : "serial"),
                            std::max(0.0, tot.loop_seconds - (cs.images + cs.neighbors + cs.operators + cs.update))});
  JsonValue a = JsonValue::object();
  for (const auto& [name, version] : library_versions())
    if (name == "sundials") a["sundials_version"] = version;
  a["nvector"] = options.vector_threads > 1 ? fmt::format("openmp ({} threads)", options.vector_threads) : "serial";
  a["stepper"] = spec.time.stepper;
  a["table"] = spec.time.table;
  a["mode"] = spec.time.dt ? "fixed_dt" : spec.time.rtol ? "adaptive" : "cfl_fixed";
  a["form"] = spec.scheme.form;
  a["spatial_order"] = spec.scheme.order;
  a["limited"] = spec.scheme.limited;
  a["lowered_faces"] = mc.lowered_faces;
  a["lowered_particles"] = mc.lowered_particles;
  a["scaled_slopes"] = mc.scaled_slopes;
  a["attempts"] = static_cast<std::int64_t>(st.attempts);
  a["error_test_failures"] = static_cast<std::int64_t>(st.error_test_failures);
  a["stability_limited_steps"] = static_cast<std::int64_t>(st.stability_limited_steps);
  a["accuracy_limited_steps"] = static_cast<std::int64_t>(st.accuracy_limited_steps);
  a["rhs_recoveries"] = static_cast<std::int64_t>(st.rhs_recoveries);
  a["invalid_rhs_returns"] = mc.invalid_returns;
  a["neighbor_list_builds"] = mc.list_builds;
  a["neighbor_rebuilds_in_rhs"] = mc.rebuilds_in_rhs;
  a["neighbor_lists_reused"] = mc.lists_reused;
  if (implicit) {
    a["implicit_table"] = spec.time.implicit_table;
    a["linear_solver"] = spec.time.linear_solver;
    a["newton_iterations"] = static_cast<std::int64_t>(st.newton_iterations);
    a["nonlinear_convergence_failures"] = static_cast<std::int64_t>(st.nonlinear_convergence_failures);
    a["linear_iterations"] = static_cast<std::int64_t>(st.linear_iterations);
    a["linear_convergence_failures"] = static_cast<std::int64_t>(st.linear_convergence_failures);
    a["linear_setups"] = static_cast<std::int64_t>(st.linear_setups);
    a["linear_rhs_evaluations"] = static_cast<std::int64_t>(st.linear_rhs_evaluations);
    a["jacobian_evaluations"] = static_cast<std::int64_t>(st.jacobian_evaluations);
    if (spec.time.linear_solver == "klu") {
      a["jacobian_rhs_evaluations"] = jac.rhs_evaluations();
      a["jacobian_colours"] = static_cast<std::int64_t>(jac.colours());
      a["jacobian_nonzeros"] = static_cast<std::int64_t>(st.jacobian_nonzeros);
      a["jacobian_seconds"] = jac.seconds();
      a["pattern_changes"] = static_cast<std::int64_t>(st.pattern_changes);
      a["klu_factorisation_seconds"] = st.factorisation_seconds;
      a["klu_fill"] = st.fill;
    }
  }
  tot.extra["arkode"] = a;
  return tot;
}

// |momentum(end) - momentum(start)| over the larger sum m |u| of the two (0 for a fluid at rest).
template <int D>
double momentum_change(const Totals<D>& start, const Totals<D>& end) {
  const double scale = std::max(start.momentum_scale, end.momentum_scale);
  return scale > 0.0 ? (end.momentum - start.momentum).norm() / scale : 0.0;
}

// summary.json "conservation": the totals at the start and end of the run (reference/Conservation.hpp).
template <int D>
JsonValue conservation_json(const Totals<D>& start, const Totals<D>& end) {
  auto scalar = [](double a, double b) {
    JsonValue v = JsonValue::object();
    v["start"] = a;
    v["end"] = b;
    v["relative_change"] = relative_change(a, b);
    return v;
  };
  auto vector = [](const Vec<D>& x) {
    JsonValue v = JsonValue::array();
    for (int k = 0; k < D; ++k) v.push_back(x[k]);
    return v;
  };
  JsonValue c = JsonValue::object();
  c["mass"] = scalar(start.mass, end.mass);
  JsonValue momentum = JsonValue::object();
  momentum["start"] = vector(start.momentum);
  momentum["end"] = vector(end.momentum);
  momentum["change_over_scale"] = momentum_change(start, end);
  c["momentum"] = momentum;
  c["energy"] = scalar(start.energy, end.energy);
  return c;
}

template <int D>
int run(const ProblemSpec& spec, const std::filesystem::path& dir, const RunControls& controls) {
  const auto t_start = Clock::now();
  // A scene or a reference the problem cannot have is bad input: fail before any output.
  // A restart reads its checkpoint first: a file that is not this problem's is bad input.
  const MemoryEstimate estimate = require_memory(spec, controls.max_memory);
  std::fprintf(stderr, "%s: about %.0f particles, %.3g MiB estimated (limit %.3g MiB)\n", spec.name.c_str(),
               estimate.particles, estimate.bytes / 1048576.0, estimate.limit / 1048576.0);
  std::optional<Checkpoint<D>> resumed;
  if (!controls.restart.empty()) {
    std::error_code ec;
    if (!std::filesystem::equivalent(controls.restart.parent_path().empty() ? "." : controls.restart.parent_path(), dir, ec))
      throw ConfigError(fmt::format("--restart {}: a restart continues in the checkpoint's directory, not {}",
                                    controls.restart.string(), dir.string()));
    resumed = read_restart<D>(spec, controls.restart);
  }
  Scene<D> scene = set_up_or_bad_input(spec, [&] { return build_scene<D>(spec); });
  set_up_or_bad_input(spec, [&] { return make_reference<D>(spec, 0.0); });
  Particles<D>& p = scene.particles;
  if (resumed) p = std::move(resumed->particles);
  const std::size_t n = p.size();
  if (n == 0) throw ConfigError(fmt::format("{}: the fluid objects contain no particles", spec.path));

  CheckpointState start;
  Totals<D> totals_start;
  if (resumed) {
    start = std::move(resumed->state);
    totals_start.mass = start.mass0, totals_start.energy = start.energy0, totals_start.momentum_scale = start.momentum_scale0;
    for (int k = 0; k < D; ++k) totals_start.momentum[k] = start.momentum0[k];
  } else {
    totals_start = totals(p, scene.materials);
    start.integrator = spec.time.integrator;
    start.mass0 = totals_start.mass, start.energy0 = totals_start.energy, start.momentum_scale0 = totals_start.momentum_scale;
    for (int k = 0; k < D; ++k) start.momentum0[k] = totals_start.momentum[k];
  }
  const int kept_snapshots = static_cast<int>(start.snapshots.size());
  const double resumed_time = start.time;
  const long resumed_step = start.step;
  const RunDirectory claimed = resumed ? RunDirectory(dir, kept_snapshots) : RunDirectory(dir, controls.overwrite);
  RunOutput<D> out(spec, dir, scene.materials, std::move(start.snapshots));
  start.snapshots.clear();
  if (!resumed && spec.output.initial_snapshot) out.snapshot(p, 0.0, 0);
  StopConditions stop(dir, controls.wall_seconds);
  const LoopTotals tot = spec.time.integrator == "arkode" ? arkode_loop<D>(spec, scene, out, stop, start)
                                                          : native_loop<D>(spec, scene, out, stop, start);
  const double t = tot.t;

  const auto t_errors = Clock::now();
  std::string reference_name;
  JsonValue errors = tot.failure.empty() ? error_json<D>(spec, p, t, reference_name) : JsonValue();
  const double t_reference = seconds_since(t_errors);
  // A run whose error norms are not finite (a NaN in the state or the reference) is not "ok".
  std::string failure = tot.failure;
  if (failure.empty() && !reference_name.empty() && !all_finite(errors))
    failure = fmt::format("the error norms against {} at t = {:.9g} are not finite", reference_name, t);
  const double wall = seconds_since(t_start);
  const double updates_per_second = tot.loop_seconds > 0 ? double(n) * double(tot.steps_run) / tot.loop_seconds : 0.0;

  JsonValue summary = JsonValue::object();
  summary["problem"] = spec.name;
  summary["status"] = !failure.empty() ? "failed" : !tot.interrupted.empty() ? "interrupted" : "ok";
  if (!failure.empty()) summary["failure"] = failure;
  if (failure.empty() && !tot.interrupted.empty()) summary["interruption"] = tot.interrupted;
  summary["dimension"] = D;
  summary["scheme"] = spec.scheme.method;
  summary["integrator"] = spec.time.integrator;
  summary["steps"] = static_cast<std::int64_t>(tot.steps);
  summary["rhs_evaluations"] = tot.rhs_evaluations;
  summary["rejected_steps"] = tot.rejected_steps;
  summary["wall_seconds"] = wall;
  summary["particles"] = static_cast<std::int64_t>(n);
  summary["particle_updates_per_second"] = updates_per_second;
  summary["final_time"] = t;
  summary["snapshots"] = out.snapshots();
  if (resumed) {
    JsonValue r = JsonValue::object();
    r["checkpoint"] = controls.restart.string();
    r["time"] = resumed_time;
    r["step"] = static_cast<std::int64_t>(resumed_step);
    r["steps_run"] = static_cast<std::int64_t>(tot.steps_run);
    summary["restart"] = r;
  }
  if (out.checkpoints() > 0) {
    JsonValue c = JsonValue::object();
    c["file"] = (dir / "checkpoint.h5").string();
    c["written"] = out.checkpoints();
    c["time"] = out.last_checkpoint().first;
    c["step"] = static_cast<std::int64_t>(out.last_checkpoint().second);
    summary["checkpoint"] = c;
  }
  JsonValue invalid = JsonValue::object();
  invalid["lowered_to_first_order"] = tot.lowered_to_first_order;
  invalid["kept_old_state"] = tot.kept_old_state;
  summary["invalid_states"] = invalid;
  for (const auto& [key, value] : std::get<JsonValue::Object>(tot.extra.variant())) summary[key] = value;
  JsonValue timings = JsonValue::object();
  std::string timing_line;
  for (const auto& [name, seconds] : tot.timings) {
    timings[name] = seconds;
    timing_line += fmt::format("{} {:.3g}, ", name, seconds);
  }
  timings["output"] = out.seconds();
  timings["reference_and_errors"] = t_reference;
  summary["timings"] = timings;
  std::vector<Component> parts = tot.components;
  parts.push_back({"output", true, fmt::format("fields: {}", fmt::join(spec.output.fields, ", ")), out.seconds()});
  JsonValue components = JsonValue::object();
  std::string active_line, inactive_line;
  for (const Component& c : parts) {
    JsonValue entry = JsonValue::object();
    entry["active"] = c.active;
    entry["what"] = c.what;
    entry["seconds"] = c.seconds;
    components[c.name] = entry;
    if (c.active)
      active_line += fmt::format("{}{} {:.3g} s ({})", active_line.empty() ? "" : ", ", c.name, c.seconds, c.what);
    else
      inactive_line += fmt::format("{}{}", inactive_line.empty() ? "; not needed: " : ", ", c.name);
  }
  summary["components"] = components;
  const Totals<D> totals_end = totals(p, scene.materials);
  summary["conservation"] = conservation_json<D>(totals_start, totals_end);
  summary["errors"] = errors;
  summary["reference"] = reference_name.empty() ? JsonValue() : JsonValue(reference_name);
  write_json_file(dir / "summary.json", summary);

  std::string errors_line = "no reference";
  if (!reference_name.empty()) {
    auto l1 = [&](const char* f) { return std::get<double>(errors[f]["L1"].variant()); };
    errors_line = fmt::format("L1 error against {}: pressure {:.4g}, density {:.4g}, velocity {:.4g}", reference_name,
                              l1("pressure"), l1("density"), l1("velocity"));
  }
  std::fprintf(stderr,
               "%s: %s at t = %.9g after %ld steps (%lld rhs evaluations, %lld rejected), %zu particles\n"
               "  wall %.3g s (%soutput %.3g, reference %.3g), %.3g particle-updates/s\n"
               "  components: %s%s\n"
               "  invalid states: %lld lowered to first order, %lld kept old state\n"
               "  conservation: energy %.6g -> %.6g (relative change %.3g), momentum change %.3g of sum m|u|\n"
               "  %s\n  summary: %s\n",
               spec.name.c_str(), failure.empty() ? "finished" : "FAILED", t, tot.steps,
               static_cast<long long>(tot.rhs_evaluations), static_cast<long long>(tot.rejected_steps), n, wall,
               timing_line.c_str(), out.seconds(), t_reference, updates_per_second, active_line.c_str(),
               inactive_line.c_str(),
               static_cast<long long>(tot.lowered_to_first_order), static_cast<long long>(tot.kept_old_state),
               totals_start.energy, totals_end.energy, relative_change(totals_start.energy, totals_end.energy),
               momentum_change(totals_start, totals_end), errors_line.c_str(), (dir / "summary.json").c_str());
  if (!failure.empty()) {
    std::fprintf(stderr, "lpm: error: %s\n", failure.c_str());
    return 1;
  }
  if (!tot.interrupted.empty()) {
    std::fprintf(stderr,
                 "lpm: interrupted by %s at t = %.9g after %ld steps; that state is the last snapshot and "
                 "%s (continue with lpm run %s --restart %s)\n",
                 tot.interrupted.c_str(), t, tot.steps, (dir / "checkpoint.h5").c_str(), spec.path.c_str(),
                 (dir / "checkpoint.h5").c_str());
    return 3;
  }
  return 0;
}

template <int D>
void reference_csv(const ProblemSpec& spec, double t, int points, const std::filesystem::path& file) {
  const auto ref = make_reference<D>(spec, t);
  if (!ref) throw ConfigError(fmt::format("{}: this problem has no reference solution", spec.path));
  std::string out = fmt::format("# {} reference '{}' at t = {:.17g}\nx,density,velocity,pressure\n", spec.name, ref->name, t);
  Vec<D> x;
  for (int k = 0; k < D; ++k) x[k] = 0.5 * (spec.lo[k] + spec.hi[k]);
  for (int j = 0; j < points; ++j) {
    x[0] = spec.lo[0] + (j + 0.5) * (spec.hi[0] - spec.lo[0]) / points;
    const ReferenceState<D> s = ref->at(x);
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", x[0], s.density, s.velocity[0], s.pressure);
  }
  write_file_atomically(file, out);
}

}  // namespace

FormOptions form_options(const ProblemSpec& spec) {
  FormOptions o;
  o.form = spec.scheme.form;
  o.order = static_cast<int>(spec.scheme.order);
  o.limited = spec.scheme.limited;
  o.limiter = limiter_from_name(spec.scheme.limiter);
  o.search = search_method_from_name(spec.scheme.neighbor_search);
  o.weight = weight_kind_from_string(spec.scheme.wls_weight);
  // The particle form needs room for its stencils (default_support); the conservative forms take
  // scheme.support as the native stepper does.
  o.support = o.form == "particle" ? std::max(spec.scheme.support, default_support(spec.dimension, o.order))
                                   : spec.scheme.support;
  o.vacuum_pressure = spec.vacuum_pressure;
  o.geometry_alpha = spec.geometry_alpha;
  o.kernel_volumes = spec.scheme.volume_update == "kernel";
  o.shear_dissipation = spec.scheme.shear_dissipation;
  o.neighbor_skin = spec.scheme.neighbor_skin;
  o.surface_closure = spec.scheme.surface_closure;
  o.pair_cfl_spacing = pair_cfl_from_name(spec.time.pair_cfl) == PairCfl::Spacing;
  o.positivity_cfl = std::min(spec.time.cfl, 1.0);  // an implicit run's CFL number may exceed 1
  return o;
}

NativeOptions native_options(const ProblemSpec& spec) {
  NativeOptions opt;
  opt.method = scheme_method_from_name(spec.scheme.method);
  opt.limiter = limiter_from_name(spec.scheme.limiter);
  opt.kernel_volumes = spec.scheme.volume_update == "kernel";
  opt.shear_dissipation = spec.scheme.shear_dissipation;
  opt.neighbor_skin = spec.scheme.neighbor_skin;
  opt.surface_closure = spec.scheme.surface_closure;
  opt.operator_reuse = spec.scheme.operator_reuse;
  opt.stencil_reuse = spec.scheme.stencil_reuse;
  opt.pair_cfl = pair_cfl_from_name(spec.time.pair_cfl);
  opt.pair_step = pair_step_from_name(spec.time.pair_step);
  opt.volume = opt.kernel_volumes ? VolumeUpdate::Mass : volume_update_from_name(spec.scheme.volume_update);
  opt.conservative = spec.scheme.form == "conservative";
  opt.search = search_method_from_name(spec.scheme.neighbor_search);
  opt.weight = weight_kind_from_string(spec.scheme.wls_weight);
  opt.support = spec.scheme.support;
  opt.alternate_sweeps = spec.time.alternate_sweeps;
  opt.vacuum_pressure = spec.vacuum_pressure;
  opt.geometry_alpha = spec.geometry_alpha;
  return opt;
}

// The machine's available memory (MemAvailable of /proc/meminfo), or its physical memory.
double available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0.0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

MemoryEstimate memory_estimate(const ProblemSpec& spec, double max_memory) {
  MemoryEstimate e;
  e.particles = set_up_or_bad_input(spec, [&] {
    switch (spec.dimension) {
      case 1: return estimated_particles<1>(spec);
      case 2: return estimated_particles<2>(spec);
      default: return estimated_particles<3>(spec);
    }
  });
  // Net peaks measured per particle (docs/performance.md, round 2: the 3D ball 5.8-7.9 KiB, the
  // 2D disk 1.7-2.0 KiB), rounded up; 1D is far below its 1 KiB.
  const double per_particle = spec.dimension == 1 ? 1024.0 : spec.dimension == 2 ? 2560.0 : 8192.0;
  double stage_vectors = 0.0;
  if (spec.time.integrator == "arkode") {
    const ArkodeTableInfo* table = find_arkode_table(spec.time.table);
    stage_vectors = (table ? table->stages : 13) + 4;  // the stages, y, the error and work vectors
  }
  const double state = 8.0 * (2 * spec.dimension + 2);  // x, u, V, E (or P) per particle
  e.bytes = e.particles * (per_particle + stage_vectors * state);
  e.limit = max_memory > 0 ? max_memory : available_memory();
  return e;
}

MemoryEstimate require_memory(const ProblemSpec& spec, double max_memory) {
  const MemoryEstimate e = memory_estimate(spec, max_memory);
  if (!(e.bytes <= e.limit))
    throw ConfigError(fmt::format("{}: about {:.3g} particles would need about {:.3g} GiB, more than the {:.3g} GiB {} "
                                  "(a larger particles.spacing, or --max-memory)",
                                  spec.path, e.particles, e.bytes / 1073741824.0, e.limit / 1073741824.0,
                                  max_memory > 0 ? "--max-memory allows" : "available on this machine"));
  return e;
}

MemoryEstimate validate_run(const ProblemSpec& spec, double max_memory) {
  const MemoryEstimate e = require_memory(spec, max_memory);
  set_up_or_bad_input(spec, [&] {
    switch (spec.dimension) {
      case 1: build_scene<1>(spec), make_reference<1>(spec, 0.0); return 0;
      case 2: build_scene<2>(spec), make_reference<2>(spec, 0.0); return 0;
      default: build_scene<3>(spec), make_reference<3>(spec, 0.0); return 0;
    }
  });
  return e;
}

void write_reference_csv(const ProblemSpec& spec, double t, int points, const std::filesystem::path& file) {
  switch (spec.dimension) {
    case 1: return reference_csv<1>(spec, t, points, file);
    case 2: return reference_csv<2>(spec, t, points, file);
    default: return reference_csv<3>(spec, t, points, file);
  }
}

int run_problem(const ProblemSpec& spec, const std::filesystem::path& output, const RunControls& controls) {
  switch (spec.dimension) {
    case 1: return run<1>(spec, output, controls);
    case 2: return run<2>(spec, output, controls);
    default: return run<3>(spec, output, controls);
  }
}

}  // namespace lpm
