#include "app/Run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "io/output/AtomicFile.hpp"
#include "io/output/Json.hpp"
#include "io/output/Snapshot.hpp"
#include "io/output/Xdmf.hpp"
#include "reference/ErrorNorms.hpp"
#include "reference/ProblemReference.hpp"
#include "scene/Setup.hpp"
#include "time/NativeStepper.hpp"

namespace lpm {
namespace {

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

std::string format_eta(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 120) return fmt::format("{:.0f}s", s);
  if (s < 7200) return fmt::format("{:.1f}min", s / 60);
  return fmt::format("{:.1f}h", s / 3600);
}

template <int D>
int run(const ProblemSpec& spec, const std::filesystem::path& dir) {
  const auto t_start = Clock::now();
  Scene<D> scene = build_scene<D>(spec);
  make_reference<D>(spec, 0.0);  // a reference the problem cannot have is bad input: fail before any output
  Particles<D>& p = scene.particles;
  const std::size_t n = p.size();
  if (n == 0) throw ConfigError(fmt::format("{}: the fluid objects contain no particles", spec.path));

  NativeStepper<D> stepper(scene.box, scene.boundary, scene.materials, native_options(spec));

  std::filesystem::create_directories(dir);
  RunMetadata meta;
  meta.problem_text = spec.text;
  meta.problem_path = spec.path;
  meta.code_version = code_version();
  meta.git_revision = git_revision();
  meta.library_versions = library_versions();
  for (const auto& k : spec.resolved) meta.scheme_parameters.emplace_back(k.path, k.value);
  XdmfSeries series(dir);
  int snapshot_index = 0;
  double t_output = 0.0;
  auto write = [&](const Particles<D>& state, double t, long step, const std::filesystem::path& file) {
    const auto t0 = Clock::now();
    const auto e = internal_energies(state, scene.materials);
    SnapshotRecord rec = write_snapshot<D>(file, state, e, t, step, snapshot_index, meta, spec.output.fields);
    t_output += seconds_since(t0);
    return rec;
  };
  auto snapshot = [&](double t, long step) {
    series.add(write(p, t, step, dir / snapshot_file_name(snapshot_index)));
    ++snapshot_index;
  };

  double t = 0.0;
  long step = 0;
  if (spec.output.initial_snapshot) snapshot(t, step);

  const double t_end = spec.time.end_time;
  std::size_t next_output = 0;
  auto last_progress = Clock::now();
  const auto t_loop = Clock::now();
  double t_prepare = 0.0, t_step = 0.0;
  std::string failure;
  Particles<D> last_good;
  double t_last_good = 0.0;
  long step_last_good = 0;
  bool unstable = false;
  while (next_output < spec.output.times.size()) {
    if (step >= spec.time.max_steps) {
      failure = fmt::format("reached time.max_steps = {} at t = {:.6g}", spec.time.max_steps, t);
      break;
    }
    auto t0 = Clock::now();
    stepper.prepare(p);
    t_prepare += seconds_since(t0);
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
      failure = fmt::format("time step collapsed: dt = {:.3g} at step {}, t = {:.9g}", dt, step, t);
      break;
    }
    last_good = p;
    t_last_good = t;
    step_last_good = step;
    t0 = Clock::now();
    stepper.step(p, dt);
    t_step += seconds_since(t0);
    t = lands ? t_target : t + dt;
    ++step;
    if (const long bad = first_bad_particle(p, scene.materials); bad >= 0) {
      unstable = true;
      const auto i = static_cast<std::size_t>(bad);
      failure = fmt::format(
          "unstable at step {}, t = {:.9g}: particle {} (id {}) has P = {:.6g}, V = {:.6g}, |u| = {:.6g}, x = ({})", step,
          t, i, p.id[i], p.P[i], p.V[i], p.u[i].norm(), fmt::join(p.x[i].data(), p.x[i].data() + D, ", "));
      break;
    }
    if (lands) {
      snapshot(t, step);
      ++next_output;
    }
    if (spec.output.progress_seconds > 0 && seconds_since(last_progress) >= spec.output.progress_seconds) {
      last_progress = Clock::now();
      const double elapsed = seconds_since(t_loop);
      std::fprintf(stderr, "step %ld  t = %.6g  dt = %.3g  ETA %s\n", step, t, dt,
                   format_eta(elapsed * (t_end - t) / std::max(t, 1e-300)).c_str());
    }
  }
  // The last good state: the one before the step that went unstable, or the current one when the
  // run stopped for another reason (max_steps, collapsing dt).
  if (!failure.empty() && step > 0) {
    if (unstable)
      write(last_good, t_last_good, step_last_good, dir / "last_good.h5");
    else
      write(p, t, step, dir / "last_good.h5");
  }
  const auto t_errors = Clock::now();
  std::string reference_name;
  JsonValue errors = failure.empty() ? error_json<D>(spec, p, t, reference_name) : JsonValue();
  const double t_reference = seconds_since(t_errors);
  const double wall = seconds_since(t_start);

  const StepCounters& c = stepper.counters();
  JsonValue summary = JsonValue::object();
  summary["problem"] = spec.name;
  summary["status"] = failure.empty() ? "ok" : "failed";
  if (!failure.empty()) summary["failure"] = failure;
  summary["dimension"] = D;
  summary["scheme"] = spec.scheme.method;
  summary["integrator"] = spec.time.integrator;
  summary["steps"] = static_cast<std::int64_t>(c.steps);
  summary["rhs_evaluations"] = static_cast<std::int64_t>(c.sweeps);
  summary["rejected_steps"] = 0;
  summary["wall_seconds"] = wall;
  summary["particles"] = static_cast<std::int64_t>(n);
  const double loop_seconds = t_prepare + t_step;
  summary["particle_updates_per_second"] = loop_seconds > 0 ? double(n) * double(c.steps) / loop_seconds : 0.0;
  summary["final_time"] = t;
  summary["snapshots"] = snapshot_index;
  JsonValue invalid = JsonValue::object();
  invalid["lowered_to_first_order"] = static_cast<std::int64_t>(c.lowered_to_first_order);
  invalid["kept_old_state"] = static_cast<std::int64_t>(c.kept_old_state);
  summary["invalid_states"] = invalid;
  JsonValue orders = JsonValue::array();
  for (auto q : c.order_used) orders.push_back(static_cast<std::int64_t>(q));
  summary["wls_order_used_last_step"] = orders;
  JsonValue timings = JsonValue::object();
  timings["neighbors_and_operators"] = t_prepare;
  timings["sweeps"] = t_step;
  timings["output"] = t_output;
  timings["reference_and_errors"] = t_reference;
  summary["timings"] = timings;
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
               "%s: %s at t = %.9g after %lld steps (%lld sweeps, %lld rejected), %zu particles\n"
               "  wall %.3g s (neighbours+operators %.3g, sweeps %.3g, output %.3g, reference %.3g), "
               "%.3g particle-updates/s\n"
               "  invalid states: %lld lowered to first order, %lld kept old state\n  %s\n  summary: %s\n",
               spec.name.c_str(), failure.empty() ? "finished" : "FAILED", t, static_cast<long long>(c.steps),
               static_cast<long long>(c.sweeps), 0LL, n, wall, t_prepare, t_step, t_output, t_reference,
               loop_seconds > 0 ? double(n) * double(c.steps) / loop_seconds : 0.0,
               static_cast<long long>(c.lowered_to_first_order), static_cast<long long>(c.kept_old_state),
               errors_line.c_str(), (dir / "summary.json").c_str());
  if (!failure.empty()) {
    std::fprintf(stderr, "lpm: error: %s\n", failure.c_str());
    return 1;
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

NativeOptions native_options(const ProblemSpec& spec) {
  NativeOptions opt;
  opt.method = scheme_method_from_name(spec.scheme.method);
  opt.limiter = limiter_from_name(spec.scheme.limiter);
  opt.volume = volume_update_from_name(spec.scheme.volume_update);
  opt.conservative = spec.scheme.form == "conservative";
  opt.search = search_method_from_name(spec.scheme.neighbor_search);
  opt.weight = weight_kind_from_string(spec.scheme.wls_weight);
  opt.support = spec.scheme.support;
  opt.alternate_sweeps = spec.time.alternate_sweeps;
  opt.vacuum_pressure = spec.vacuum_pressure;
  opt.geometry_alpha = spec.geometry_alpha;
  return opt;
}

void validate_run(const ProblemSpec& spec) {
  switch (spec.dimension) {
    case 1: build_scene<1>(spec), make_reference<1>(spec, 0.0); return;
    case 2: build_scene<2>(spec), make_reference<2>(spec, 0.0); return;
    default: build_scene<3>(spec), make_reference<3>(spec, 0.0); return;
  }
}

void write_reference_csv(const ProblemSpec& spec, double t, int points, const std::filesystem::path& file) {
  switch (spec.dimension) {
    case 1: return reference_csv<1>(spec, t, points, file);
    case 2: return reference_csv<2>(spec, t, points, file);
    default: return reference_csv<3>(spec, t, points, file);
  }
}

int run_problem(const ProblemSpec& spec, const std::filesystem::path& output) {
  switch (spec.dimension) {
    case 1: return run<1>(spec, output);
    case 2: return run<2>(spec, output);
    default: return run<3>(spec, output);
  }
}

}  // namespace lpm
