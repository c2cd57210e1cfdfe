#include "problems/Registry.hpp"

#include "problems/Kinds.hpp"

namespace lpm {

const std::vector<KindEntry>& problem_kinds() {
  static const std::vector<KindEntry> kinds{uniform_kind(),    gaussian_pulse_kind(), riemann_kind(),
                                            sound_wave_kind(), yee_vortex_kind(),     gresho_vortex_kind(),
                                            noh_kind(),        sedov_kind(),          kelvin_helmholtz_kind(),
                                            rotating_disk_kind()};
  return kinds;
}

std::vector<std::string> problem_kind_names() {
  std::vector<std::string> names;
  for (const KindEntry& k : problem_kinds()) names.push_back(k.name);
  return names;
}

const KindEntry* find_problem_kind(const std::string& name) {
  for (const KindEntry& k : problem_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

}  // namespace lpm
