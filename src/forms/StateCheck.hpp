#pragma once
// The state check of every form, in one place: a particle is admissible when (P, V) is a valid
// state of its EOS (V > 0, P above the floor, both finite) and its position and velocity are
// finite; the first one that is not is recorded as an InvalidParticle for the diagnostics.
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "eos/Eos.hpp"
#include "forms/Form.hpp"

namespace lpm {

// Throws std::invalid_argument when a state (or a particle set) has `got` values, not `want`.
inline void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + ": state has " + std::to_string(got) + " values, expected " +
                                std::to_string(want));
}

inline bool admissible_particle(const Eos& eos, double P, double V, std::span<const double> x,
                                std::span<const double> u) {
  if (!is_valid_state(eos, P, V)) return false;
  for (double v : x)
    if (!std::isfinite(v)) return false;
  for (double v : u)
    if (!std::isfinite(v)) return false;
  return true;
}

inline InvalidParticle invalid_particle(std::size_t index, std::int64_t id, double P, double V,
                                        std::span<const double> x, std::span<const double> u) {
  InvalidParticle bad{index, id, P, V, 0.0, {}};
  double speed2 = 0.0;
  for (double v : u) speed2 += v * v;
  bad.speed = std::sqrt(speed2);
  for (std::size_t k = 0; k < x.size() && k < bad.x.size(); ++k) bad.x[k] = x[k];
  return bad;
}

}  // namespace lpm
