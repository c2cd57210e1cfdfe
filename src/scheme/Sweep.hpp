#pragma once
// One directional sweep of the LP scheme over all particles: derivatives of u_k, P and V from
// the one-sided operators (built once per step by the caller), then the pointwise upwind or
// Beam-Warming update of Upwind.hpp. Invalid results are recomputed at first order, then the
// old state is kept; both are counted (METHOD.md section 2).
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eos/Eos.hpp"
#include "geometry/KeyDoc.hpp"
#include "particles/Particles.hpp"
#include "scheme/Upwind.hpp"
#include "wls/Operators.hpp"

namespace lpm {

// The problem-file names of the schemes, limiters and volume updates, and their maps (each name
// list is the one the config offers and lpm info prints).
enum class SchemeMethod { Upwind, BeamWarmingFrozen, BeamWarming, BeamWarmingLimited };
const std::vector<std::string>& scheme_method_names();  // "upwind", "beam_warming", ...
SchemeMethod scheme_method_from_name(std::string_view name);
const char* scheme_method_name(SchemeMethod);
const std::vector<std::string>& limiter_names();  // "van_leer", "mc", "minmod"
Limiter limiter_from_name(std::string_view name);
const char* limiter_name(Limiter);
const std::vector<std::string>& volume_update_names();  // "characteristic", "mass"
VolumeUpdate volume_update_from_name(std::string_view name);

// Their keys (scheme.method, scheme.limiter, scheme.volume_update); volume_update also offers
// "kernel", the 2D/3D conservative form's (PairwiseOptions::kernel_volumes).
inline constexpr KeyDoc kMethodKey{"method", "Spatial/temporal scheme."};
inline constexpr KeyDoc kLimiterKey{"limiter", "Flux limiter of beam_warming_limited."};
inline constexpr KeyDoc kVolumeUpdateKey{
    "volume_update",
    "How V advances: the paper's characteristic (isentropic) form, or mass conservation V_t = V u_x; "
    "conservative form in 2D/3D: kernel takes V from the kernel sums of the positions instead of "
    "the volume fluxes (the other values keep the fluxes)."};

struct SweepOptions {
  SchemeMethod method = SchemeMethod::BeamWarming;
  Limiter limiter = Limiter::VanLeer;
  VolumeUpdate volume = VolumeUpdate::Characteristic;
};
inline int spatial_order(SchemeMethod m) { return m == SchemeMethod::Upwind ? 1 : 2; }

// The one-sided operators along one axis. `left2/right2` are only set for second-order methods.
// Their first-order ones (left1/right1) serve only the fallback at invalid states, so they may be
// left unset and built by build_first_order, called once outside the parallel loop, when a sweep
// first meets an invalid state (most steps never do).
template <int D>
struct AxisOperators {
  const WlsOperators<D>* left1 = nullptr;
  const WlsOperators<D>* right1 = nullptr;
  const WlsOperators<D>* left2 = nullptr;
  const WlsOperators<D>* right2 = nullptr;
  std::function<void(AxisOperators<D>&)> build_first_order;  // sets left1 and right1
};

struct SweepCounters {
  std::int64_t lowered_to_first_order = 0;  // invalid second-order result, redone at first order
  std::int64_t kept_old_state = 0;          // first order invalid too: state left unchanged
};

// The fields the operators are applied to: fluid values followed by the values of boundary
// images (mirrors, ghosts), in the source order the operators were built on.
struct SweepFields {
  std::span<const double> uk, P, V;
  std::span<const double> h;  // local spacing (m V)^(1/D) of each fluid particle, fixed within a step
};

// Scratch arrays reused between sweeps, so sweeps do not allocate.
struct SweepScratch {
  std::vector<double> V, u, P;
  std::vector<std::uint8_t> redo;
};

template <int D>
SweepCounters sweep(Particles<D>& p, const std::vector<Eos>& materials, const AxisOperators<D>& ops,
                    const SweepFields& fields, int axis, double dt, const SweepOptions& options,
                    SweepScratch& scratch);

}  // namespace lpm
