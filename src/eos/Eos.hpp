#pragma once
// Equations of state in the form e = e(P, V) used by the Lagrangian LP equations
// (METHOD.md section 1). The physics is a set of pure functions on small value types:
//   internal_energy(eos, P, V), pressure_from_internal_energy(eos, e, V),
//   bulk_modulus_K(eos, P, V) = (P + e_V) / e_P, sound_speed(eos, P, V) = V sqrt(K),
//   is_valid_state(eos, P, V).
// Run-time choice goes through the Eos variant; inner loops may dispatch once per sweep.
#include <cmath>
#include <string>
#include <variant>

namespace lpm {

// e = P V / (gamma - 1)
struct Polytropic {
  double gamma = 1.4;
};

// e = (P + gamma Pinf) V / (gamma - 1) - einf. Valid states need P > -Pinf.
struct StiffenedGas {
  double gamma = 4.4;
  double Pinf = 0.0;
  double einf = 0.0;
};

using Eos = std::variant<Polytropic, StiffenedGas>;

inline double internal_energy(const Polytropic& g, double P, double V) { return P * V / (g.gamma - 1.0); }
inline double internal_energy(const StiffenedGas& s, double P, double V) {
  return (P + s.gamma * s.Pinf) * V / (s.gamma - 1.0) - s.einf;
}

inline double pressure_from_internal_energy(const Polytropic& g, double e, double V) { return (g.gamma - 1.0) * e / V; }
inline double pressure_from_internal_energy(const StiffenedGas& s, double e, double V) {
  return (s.gamma - 1.0) * (e + s.einf) / V - s.gamma * s.Pinf;
}

// K = (P + de/dV) / (de/dP); then c = V sqrt(K).
inline double bulk_modulus_K(const Polytropic& g, double P, double V) { return g.gamma * P / V; }
inline double bulk_modulus_K(const StiffenedGas& s, double P, double V) { return s.gamma * (P + s.Pinf) / V; }

// G = V K (gamma P or gamma (P + Pinf)); appears in the second time derivatives.
inline double stiffness_G(const Polytropic& g, double P, double) { return g.gamma * P; }
inline double stiffness_G(const StiffenedGas& s, double P, double) { return s.gamma * (P + s.Pinf); }

inline double sound_speed(const Polytropic& g, double P, double V) { return std::sqrt(g.gamma * P * V); }
inline double sound_speed(const StiffenedGas& s, double P, double V) { return std::sqrt(s.gamma * (P + s.Pinf) * V); }

// Minimum pressure for which the EOS is hyperbolic (c^2 > 0).
inline double pressure_floor(const Polytropic&) { return 0.0; }
inline double pressure_floor(const StiffenedGas& s) { return -s.Pinf; }

inline double gamma_of(const Polytropic& g) { return g.gamma; }
inline double gamma_of(const StiffenedGas& s) { return s.gamma; }

template <class E>
inline bool is_valid_state(const E& eos, double P, double V) {
  return std::isfinite(P) && std::isfinite(V) && V > 0.0 && P > pressure_floor(eos);
}

inline std::string eos_name(const Polytropic&) { return "polytropic"; }
inline std::string eos_name(const StiffenedGas&) { return "stiffened_gas"; }

// Variant front-ends: one dispatch per call. Hot loops should std::visit once outside the loop.
inline double internal_energy(const Eos& e, double P, double V) {
  return std::visit([&](const auto& x) { return internal_energy(x, P, V); }, e);
}
inline double pressure_from_internal_energy(const Eos& e, double en, double V) {
  return std::visit([&](const auto& x) { return pressure_from_internal_energy(x, en, V); }, e);
}
inline double bulk_modulus_K(const Eos& e, double P, double V) {
  return std::visit([&](const auto& x) { return bulk_modulus_K(x, P, V); }, e);
}
inline double stiffness_G(const Eos& e, double P, double V) {
  return std::visit([&](const auto& x) { return stiffness_G(x, P, V); }, e);
}
inline double sound_speed(const Eos& e, double P, double V) {
  return std::visit([&](const auto& x) { return sound_speed(x, P, V); }, e);
}
inline double pressure_floor(const Eos& e) {
  return std::visit([&](const auto& x) { return pressure_floor(x); }, e);
}
inline double gamma_of(const Eos& e) {
  return std::visit([&](const auto& x) { return gamma_of(x); }, e);
}
inline bool is_valid_state(const Eos& e, double P, double V) {
  return std::visit([&](const auto& x) { return is_valid_state(x, P, V); }, e);
}
inline std::string eos_name(const Eos& e) {
  return std::visit([&](const auto& x) { return eos_name(x); }, e);
}

}  // namespace lpm
