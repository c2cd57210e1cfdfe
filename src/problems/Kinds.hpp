#pragma once
// The entry of each problem kind, one per file of this folder (Registry.cpp lists them).
#include "problems/Registry.hpp"

namespace lpm {

KindEntry uniform_kind();
KindEntry gaussian_pulse_kind();
KindEntry riemann_kind();
KindEntry sound_wave_kind();
KindEntry yee_vortex_kind();
KindEntry gresho_vortex_kind();
KindEntry noh_kind();
KindEntry sedov_kind();
KindEntry kelvin_helmholtz_kind();
KindEntry rotating_disk_kind();

}  // namespace lpm
