#include "scheme/Sweep.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/Named.hpp"
#include "geometry/Threads.hpp"

namespace lpm {

namespace {

constexpr Named<SchemeMethod> kMethods[] = {{"upwind", SchemeMethod::Upwind},
                                            {"beam_warming", SchemeMethod::BeamWarming},
                                            {"beam_warming_frozen", SchemeMethod::BeamWarmingFrozen},
                                            {"beam_warming_limited", SchemeMethod::BeamWarmingLimited}};
constexpr Named<Limiter> kLimiters[] = {{"van_leer", Limiter::VanLeer}, {"mc", Limiter::MC}, {"minmod", Limiter::Minmod}};
constexpr Named<VolumeUpdate> kVolumeUpdates[] = {{"characteristic", VolumeUpdate::Characteristic},
                                                  {"mass", VolumeUpdate::Mass}};

}  // namespace

const std::vector<std::string>& scheme_method_names() {
  static const std::vector<std::string> v = names_of(kMethods);
  return v;
}
SchemeMethod scheme_method_from_name(std::string_view name) { return value_of(kMethods, name, "scheme method"); }
const char* scheme_method_name(SchemeMethod m) { return name_of(kMethods, m); }

const std::vector<std::string>& limiter_names() {
  static const std::vector<std::string> v = names_of(kLimiters);
  return v;
}
Limiter limiter_from_name(std::string_view name) { return value_of(kLimiters, name, "limiter"); }
const char* limiter_name(Limiter l) { return name_of(kLimiters, l); }

const std::vector<std::string>& volume_update_names() {
  static const std::vector<std::string> v = names_of(kVolumeUpdates);
  return v;
}
VolumeUpdate volume_update_from_name(std::string_view name) { return value_of(kVolumeUpdates, name, "volume update"); }


namespace {

struct SweepDerivatives {
  OneSidedDerivatives u, P, V;
};

// d/dx_axis (and, with second, d2/dx_axis^2) of u and P, and (with_V) d/dx_axis of V, from the
// left and right stencils at particle i: one pass over each stencil for all fields, each sum
// taken term by term in stencil order from 0, as apply() takes it (the same bits).
template <int D>
SweepDerivatives derivatives(const WlsOperators<D>& left, const WlsOperators<D>& right, int axis, std::size_t i,
                             std::span<const double> u, std::span<const double> P, std::span<const double> V,
                             bool second, bool with_V) {
  SweepDerivatives g;
  auto side = [&](const WlsOperators<D>& ops, double& du, double& du2, double& dP, double& dP2, double& dV) {
    const Index begin = ops.offsets[i];
    const std::size_t len = static_cast<std::size_t>(ops.offsets[i + 1] - begin);
    const double* w = ops.weights.data() + static_cast<std::size_t>(begin) * ops.n_rows;
    const double* w1 = w + ops.row[static_cast<int>(first_derivative(axis))] * len;
    const double* w2 = second ? w + ops.row[static_cast<int>(second_derivative(axis, axis))] * len : nullptr;
    const Index* nb = ops.neighbors.data() + begin;
    const double ui = u[i], Pi = P[i], Vi = V[i];
    double a = 0.0, b = 0.0, c = 0.0, d = 0.0, e = 0.0;
    for (std::size_t k = 0; k < len; ++k) {
      const Index j = nb[k];
      const double fu = u[j] - ui, fP = P[j] - Pi;
      a += w1[k] * fu;
      c += w1[k] * fP;
      if (with_V) e += w1[k] * (V[j] - Vi);
      if (second) {
        b += w2[k] * fu;
        d += w2[k] * fP;
      }
    }
    du = a, du2 = b, dP = c, dP2 = d, dV = e;
  };
  side(left, g.u.left, g.u.left2, g.P.left, g.P.left2, g.V.left);
  side(right, g.u.right, g.u.right2, g.P.right, g.P.right2, g.V.right);
  return g;
}

}  // namespace

template <int D>
SweepCounters sweep(Particles<D>& p, const std::vector<Eos>& materials, const AxisOperators<D>& ops,
                    const SweepFields& fields, int axis, double dt, const SweepOptions& options,
                    SweepScratch& scratch) {
  const SchemeMethod method = options.method;
  const std::size_t n = p.size();
  const std::span<const double> uk = fields.uk, P = fields.P, V = fields.V;
  const SecondOrderTerms terms = method == SchemeMethod::Upwind          ? SecondOrderTerms::None
                                 : method == SchemeMethod::BeamWarmingFrozen ? SecondOrderTerms::Frozen
                                                                             : SecondOrderTerms::Full;
  // Rates are computed from the sweep's initial state for all particles before any update,
  // so new values are written to separate arrays.
  auto& newV = scratch.V;
  auto& newu = scratch.u;
  auto& newP = scratch.P;
  newV.resize(n);
  newu.resize(n);
  newP.resize(n);
  auto& redo = scratch.redo;  // second-order result invalid: redone at first order after the pass
  redo.assign(n, 0);
  std::int64_t lowered = 0, kept = 0;
  const std::int64_t n_particles = static_cast<std::int64_t>(n);
  auto first_order = [&](const AxisOperators<D>& first, std::size_t i, std::int64_t& kept_here) {
    const Eos& eos = materials[p.material[i]];
    const SweepState s{p.V[i], p.u[i][axis], p.P[i]};
    const SweepMaterial mat = sweep_material(eos, s.P, s.V);
    const auto g = derivatives(*first.left1, *first.right1, axis, i, uk, P, V, false, false);
    const SweepState r = upwind_rate(s, mat, g.u, g.P, {}, dt, SecondOrderTerms::None, options.volume);
    SweepState next{s.V + dt * r.V, s.u + dt * r.u, s.P + dt * r.P};
    if (!(is_valid_state(eos, next.P, next.V) && std::isfinite(next.u))) {
      ++kept_here;
      next = s;
    }
    newV[i] = next.V;
    newu[i] = next.u;
    newP[i] = next.P;
  };
  if (terms == SecondOrderTerms::None) {
#pragma omp parallel for reduction(+ : kept) schedule(static) if (n_particles >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n_particles; ++i) first_order(ops, static_cast<std::size_t>(i), kept);
  } else {
#pragma omp parallel for reduction(+ : lowered) schedule(static) if (n_particles >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n_particles; ++i) {
      const Eos& eos = materials[p.material[i]];
      const SweepState s{p.V[i], p.u[i][axis], p.P[i]};
      const SweepMaterial mat = sweep_material(eos, s.P, s.V);
      const bool limited = method == SchemeMethod::BeamWarmingLimited;
      const auto g = derivatives(*ops.left2, *ops.right2, axis, i, uk, P, V, true,
                                 limited || terms == SecondOrderTerms::Full);
      const SweepState r = limited ? limited_rate(s, mat, g.u, g.P, g.V, dt, fields.h[i], options.limiter, options.volume)
                                   : upwind_rate(s, mat, g.u, g.P, g.V, dt, terms, options.volume);
      const SweepState next{s.V + dt * r.V, s.u + dt * r.u, s.P + dt * r.P};
      if (is_valid_state(eos, next.P, next.V) && std::isfinite(next.u)) {
        newV[i] = next.V;
        newu[i] = next.u;
        newP[i] = next.P;
      } else {
        redo[i] = 1;
        ++lowered;
      }
    }
    // The rates come from the sweep's initial state (p is written only below), so the first-order
    // pass after the second-order one gives what an inline fallback would.
    if (lowered > 0) {
      AxisOperators<D> first = ops;
      if (first.left1 == nullptr || first.right1 == nullptr) {
        if (!ops.build_first_order) throw std::invalid_argument("sweep: no first-order operators for the fallback");
        ops.build_first_order(first);
      }
#pragma omp parallel for reduction(+ : kept) schedule(static) if (n_particles >= kMinParallelParticles)
      for (std::int64_t i = 0; i < n_particles; ++i)
        if (redo[i]) first_order(first, static_cast<std::size_t>(i), kept);
    }
  }
#pragma omp parallel for schedule(static) if (n_particles >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n_particles; ++i) {
    p.V[i] = newV[i];
    p.u[i][axis] = newu[i];
    p.P[i] = newP[i];
  }
  return SweepCounters{lowered, kept};
}

template SweepCounters sweep<1>(Particles<1>&, const std::vector<Eos>&, const AxisOperators<1>&,
                                const SweepFields&, int, double, const SweepOptions&, SweepScratch&);
template SweepCounters sweep<2>(Particles<2>&, const std::vector<Eos>&, const AxisOperators<2>&,
                                const SweepFields&, int, double, const SweepOptions&, SweepScratch&);
template SweepCounters sweep<3>(Particles<3>&, const std::vector<Eos>&, const AxisOperators<3>&,
                                const SweepFields&, int, double, const SweepOptions&, SweepScratch&);

}  // namespace lpm
