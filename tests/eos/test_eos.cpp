// EOS: hand values and thermodynamic identities. K = (P + e_V) / e_P is checked against
// centred finite differences of e(P, V). The P step is scaled by |P| + Pinf, the size of e's
// terms, so cancellation costs ~1e-16 |e| / h ~ 1e-12 relative; centred differences of a
// function smooth in P and V leave truncation below 1e-10, so 1e-7 still catches any wrong formula.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "eos/Eos.hpp"

using namespace lpm;

namespace {

template <class E>
double K_from_energy(const E& eos, double P, double V) {
  const double hP = 1e-4 * (std::abs(P) - pressure_floor(eos) + 1.0), hV = 1e-5 * V;
  const double eP = (internal_energy(eos, P + hP, V) - internal_energy(eos, P - hP, V)) / (2 * hP);
  const double eV = (internal_energy(eos, P, V + hV) - internal_energy(eos, P, V - hV)) / (2 * hV);
  return (P + eV) / eP;
}

}  // namespace

TEST_CASE("polytropic gas: hand values", "[eos]") {
  const Polytropic g{1.4};
  // rho = 1, P = 1: e = 1/(0.4) = 2.5, c = sqrt(1.4), K = 1.4.
  CHECK(internal_energy(g, 1.0, 1.0) == Approx(2.5).epsilon(1e-15));
  CHECK(sound_speed(g, 1.0, 1.0) == Approx(std::sqrt(1.4)).epsilon(1e-15));
  CHECK(bulk_modulus_K(g, 1.0, 1.0) == Approx(1.4).epsilon(1e-15));
  // Sod right state: rho = 0.125, P = 0.1: c = sqrt(1.4 * 0.1 / 0.125) = 1.0583005244258363.
  CHECK(sound_speed(g, 0.1, 8.0) == Approx(1.0583005244258363).epsilon(1e-14));
  CHECK(pressure_from_internal_energy(g, internal_energy(g, 0.1, 8.0), 8.0) == Approx(0.1).epsilon(1e-14));
  CHECK(is_valid_state(g, 1e-12, 1.0));
  CHECK_FALSE(is_valid_state(g, 0.0, 1.0));
  CHECK_FALSE(is_valid_state(g, 1.0, 0.0));
  CHECK_FALSE(is_valid_state(g, std::nan(""), 1.0));
}

TEST_CASE("stiffened gas: hand values and the valid-state bound", "[eos]") {
  const StiffenedGas w{6.0, 7000.0, 0.0};
  // The paper's liquid: rho = 1, P = 0: c^2 = 6 * 7000 = 42000.
  CHECK(sound_speed(w, 0.0, 1.0) == Approx(std::sqrt(42000.0)).epsilon(1e-15));
  CHECK(bulk_modulus_K(w, 0.0, 1.0) == Approx(42000.0).epsilon(1e-15));
  CHECK(internal_energy(w, 0.0, 1.0) == Approx(6.0 * 7000.0 / 5.0).epsilon(1e-15));
  CHECK(is_valid_state(w, -6999.0, 1.0));
  CHECK_FALSE(is_valid_state(w, -7000.0, 1.0));
  const StiffenedGas e{4.4, 6e8, 1.0e5};
  CHECK(pressure_from_internal_energy(e, internal_energy(e, 1e5, 1e-3), 1e-3) == Approx(1e5).epsilon(1e-9));
  CHECK(internal_energy(e, 1e5, 1e-3) == Approx((1e5 + 4.4 * 6e8) * 1e-3 / 3.4 - 1e5).epsilon(1e-15));
}

TEST_CASE("identities: c^2 = V^2 K, K = (P + e_V)/e_P, G = V K, through the variant", "[eos]") {
  const std::vector<Eos> all{Polytropic{1.4}, Polytropic{5.0 / 3.0}, StiffenedGas{6.0, 7000.0, 0.0},
                             StiffenedGas{4.4, 6e8, 2e3}};
  for (const Eos& eos : all) {
    for (double V : {0.5, 1.0, 100.0}) {
      for (double P : {0.01, 1.0, 5.0, 1e3}) {
        INFO(eos_name(eos) << " P=" << P << " V=" << V);
        const double K = bulk_modulus_K(eos, P, V);
        const double c = sound_speed(eos, P, V);
        CHECK(c * c == Approx(V * V * K).epsilon(1e-13));
        CHECK(std::visit([&](const auto& e) { return K_from_energy(e, P, V); }, eos) == Approx(K).epsilon(1e-7));
        CHECK(stiffness_G(eos, P, V) == Approx(V * K).epsilon(1e-14));
        // e holds P + gamma Pinf: the round trip loses a few ulps of that sum, not of P.
        const double scale = std::abs(P) - gamma_of(eos) * pressure_floor(eos);
        CHECK(pressure_from_internal_energy(eos, internal_energy(eos, P, V), V) ==
              Approx(P).epsilon(0).margin(8 * std::numeric_limits<double>::epsilon() * scale));
      }
    }
  }
}
