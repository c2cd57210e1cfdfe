#pragma once
// The exact or reference solution of a problem at time t, for error norms: exact for uniform
// states, Riemann problems along any normal (the 1D solution of the normal coordinate, valid
// until waves reach the box ends or each other), linear sound waves (exact to O(amplitude^2)),
// the Yee and Gresho vortices (advected with the background velocity), Noh and Sedov
// (polytropic); linear acoustics of a disk or ball with a free surface (a centred Gaussian
// pulse at small amplitude, reference/FreeSurfaceAcoustics.hpp); a fine-grid PLM-HLLC-RK3 solution for the Gaussian pulse (1D, or radial
// with the cylindrical/spherical source terms in 2D/3D when the box is not periodic).
#include <functional>
#include <optional>
#include <string>

#include "geometry/Vec.hpp"
#include "io/config/ProblemConfig.hpp"
#include "reference/ExactRiemann.hpp"

namespace lpm {

template <int D>
struct ReferenceState {
  double density, pressure;
  Vec<D> velocity;
};

template <int D>
struct ReferenceSolution {
  std::string name;  // "exact_uniform", "exact_riemann", "linear_sound_wave", "exact_yee_vortex",
                     // "exact_gresho_vortex", "exact_noh", "exact_sedov", "grid_plm_hllc_<cells>",
                     // "linear_acoustics_free_surface"
  std::function<ReferenceState<D>(const Vec<D>&)> at;
};

// nullopt when the problem has no reference (several fluids, or spec.reference.kind == "none").
// Throws ConfigError when a reference kind was requested that this problem does not have.
template <int D>
std::optional<ReferenceSolution<D>> make_reference(const ProblemSpec& spec, double t);

}  // namespace lpm
