#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "reference/ExactRiemann.hpp"

using namespace lpm;

namespace {

constexpr RiemannMaterial kAir{1.4, 0.0};

// A tabulated value with d decimals is the true value rounded: it is within half a unit of the
// last digit (plus a little for the tabulation's own iteration tolerance, 1e-6 in Toro's code).
void check_tabulated(double computed, double tabulated, int decimals, double units = 0.5) {
  const double tol = units * std::pow(10.0, -decimals) * (1.0 + 1e-6);
  INFO("computed " << computed << " tabulated " << tabulated);
  CHECK(std::abs(computed - tabulated) <= tol);
}

double specific_energy(const RiemannMaterial& m, double rho, double p) {
  return (p + m.gamma * m.Pinf) / ((m.gamma - 1.0) * rho);
}

// Rankine-Hugoniot conditions in the shock frame: mass, momentum and energy fluxes agree.
void check_rankine_hugoniot(const PrimitiveState& a, const PrimitiveState& b, double S, const RiemannMaterial& m) {
  const double va = a.u - S, vb = b.u - S;
  const double ja = a.rho * va, jb = b.rho * vb;
  const double mom_a = ja * va + a.p, mom_b = jb * vb + b.p;
  const double en_a = ja * (specific_energy(m, a.rho, a.p) + a.p / a.rho + 0.5 * va * va);
  const double en_b = jb * (specific_energy(m, b.rho, b.p) + b.p / b.rho + 0.5 * vb * vb);
  // Each flux is compared relative to the largest term that enters it, so 1e-10 is a few hundred
  // times round-off after the 1e-12 iteration tolerance.
  const double mass_scale = std::abs(ja) + std::abs(jb);
  const double mom_scale = std::abs(ja * va) + std::abs(a.p + m.Pinf) + std::abs(b.p + m.Pinf);
  const double en_scale = std::abs(en_a) + std::abs(en_b) + std::abs(ja) * (m.Pinf / a.rho + m.Pinf / b.rho);
  CHECK(std::abs(ja - jb) <= 1e-10 * mass_scale);
  CHECK(std::abs(mom_a - mom_b) <= 1e-10 * mom_scale);
  CHECK(std::abs(en_a - en_b) <= 1e-10 * en_scale);
}

// Inside a left-facing centred fan: u - c = xi, u + 2c/(gamma-1) and (p + Pinf)/rho^gamma constant.
// Right-facing: u + c = xi and u - 2c/(gamma-1) constant. sign = -1 for left, +1 for right.
void check_fan(const ExactRiemannSolution& s, const PrimitiveState& K, const RiemannMaterial& m, double xi_a,
               double xi_b, int sign) {
  const double g = m.gamma;
  const double cK = sound_speed(m, K);
  const double invariant = K.u - sign * 2.0 * cK / (g - 1.0);
  const double entropy = (K.p + m.Pinf) / std::pow(K.rho, g);
  for (int k = 1; k < 10; ++k) {
    const double xi = xi_a + (xi_b - xi_a) * k / 10.0;
    const PrimitiveState w = s.sample(xi);
    const double c = sound_speed(m, w);
    const double scale = std::abs(K.u) + cK;
    CHECK(std::abs(w.u + sign * c - xi) <= 1e-12 * scale);
    CHECK(std::abs(w.u - sign * 2.0 * c / (g - 1.0) - invariant) <= 1e-12 * scale);
    CHECK(std::abs((w.p + m.Pinf) / std::pow(w.rho, g) - entropy) <= 1e-12 * entropy);
  }
}

struct ToroCase {
  PrimitiveState L, R;
  double p, u, rhoL, rhoR;
  int dp, du, drho;  // decimals tabulated
  // The same star values to 17 digits, from an independent 30-digit computation (mpmath
  // findroot on Toro's f_L + f_R + du = 0, with the data as printed).
  double p_hp, u_hp, rhoL_hp, rhoR_hp;
};

}  // namespace

TEST_CASE("Exact Riemann solver reproduces Toro's tables 4.2-4.3 (tests 1-5, gamma = 1.4)", "[reference][riemann]") {
  const ToroCase cases[] = {
      {{1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 0.30313, 0.92745, 0.42632, 0.26557, 5, 5, 5,
       0.30313017805064682, 0.92745262004894995, 0.42631942817849519, 0.26557371170530706},
      {{1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, 0.00189, 0.0, 0.02185, 0.02185, 5, 5, 5,
       0.001893873420054763, 0.0, 0.021852118206812831, 0.021852118206812831},
      {{1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 460.894, 19.5975, 0.57506, 5.99924, 3, 4, 5,
       460.89378749138354, 19.597451388723052, 0.57506229847655549, 5.999240704796234},
      {{1.0, 0.0, 0.01}, {1.0, 0.0, 100.0}, 46.0950, -6.19633, 5.99242, 0.57511, 4, 5, 5,
       46.095044248867966, -6.1963282497870359, 5.9924168635152249, 0.5751127897824123},
      {{5.99924, 19.5975, 460.894}, {5.99242, -6.19633, 46.0950}, 1691.64, 8.68975, 14.2823, 31.0426, 2, 5, 4,
       1691.6469553991261, 8.6897744116323806, 14.282349951978402, 31.042601641619876},
  };
  int n = 0;
  for (const ToroCase& c : cases) {
    INFO("Toro test " << ++n);
    const ExactRiemannSolution s = solve_riemann(c.L, c.R, kAir);
    CHECK(s.kind == ExactRiemannSolution::Kind::Regular);
    // Toro's test-5 p* and u* are 0.7 and 2.4 units of the last digit away from the value
    // for the data as printed (1691.64696, 8.6897744, confirmed at 30 digits): his test-5 input is
    // the rounded star state of tests 3 and 4 and the table was evidently computed from more digits.
    const double units = n == 5 ? 3.0 : 0.5;
    check_tabulated(s.p_star, c.p, c.dp, units);
    check_tabulated(s.u_star, c.u, c.du, units);
    check_tabulated(s.rho_star_left, c.rhoL, c.drho);
    check_tabulated(s.rho_star_right, c.rhoR, c.drho);
    // Iteration converged to 1e-12 relative; the wave-curve evaluations add a few ulps.
    CHECK(std::abs(s.p_star - c.p_hp) <= 1e-11 * c.p_hp);
    CHECK(std::abs(s.u_star - c.u_hp) <= 1e-11 * (std::abs(c.u_hp) + sound_speed(kAir, c.L)));
    CHECK(std::abs(s.rho_star_left - c.rhoL_hp) <= 1e-11 * c.rhoL_hp);
    CHECK(std::abs(s.rho_star_right - c.rhoR_hp) <= 1e-11 * c.rhoR_hp);
    // The sampled star region agrees with the star values.
    const PrimitiveState left_star = s.sample(s.u_star - 1e-9);
    const PrimitiveState right_star = s.sample(s.u_star + 1e-9);
    CHECK(left_star.rho == s.rho_star_left);
    CHECK(right_star.rho == s.rho_star_right);
    CHECK(left_star.p == s.p_star);
  }
}

TEST_CASE("Toro test 1 has the Sod wave structure and sampling is consistent", "[reference][riemann]") {
  const PrimitiveState L{1.0, 0.0, 1.0}, R{0.125, 0.0, 0.1};
  const ExactRiemannSolution s = solve_riemann(L, R, kAir);
  CHECK(s.left_wave == RiemannWave::Rarefaction);
  CHECK(s.right_wave == RiemannWave::Shock);
  const double S = s.right_shock_speed();
  // Toro table 4.3 lists the shock speed 1.75216 for test 1.
  CHECK(std::abs(S - 1.75216) <= 0.5e-5 * (1.0 + 1e-6));
  check_rankine_hugoniot(R, {s.rho_star_right, s.u_star, s.p_star}, S, kAir);
  const double cL = sound_speed(kAir, L);
  const double c_star = sound_speed(kAir, {s.rho_star_left, s.u_star, s.p_star});
  check_fan(s, L, kAir, -cL, s.u_star - c_star, -1);
  CHECK(s.sample(-cL - 1e-9).rho == L.rho);
  CHECK(s.sample(S + 1e-9).rho == R.rho);
  const PrimitiveState at = s.sample(0.5 + 0.3 * 0.2, 0.2, 0.5);
  const PrimitiveState via_xi = s.sample(0.3);
  CHECK(at.rho == via_xi.rho);
  CHECK(s.sample(0.4, 0.0, 0.5).rho == L.rho);
  CHECK(s.sample(0.6, 0.0, 0.5).rho == R.rho);
}

TEST_CASE("Stiffened gas: Rankine-Hugoniot across shocks and invariants across fans", "[reference][riemann]") {
  SECTION("water (gamma 4.4, Pinf 6e8) against air: rarefaction into the water, shock into the air") {
    const RiemannMaterial water{4.4, 6e8}, air{1.4, 0.0};
    const PrimitiveState L{1000.0, 0.0, 1e9}, R{50.0, 0.0, 1e5};
    const ExactRiemannSolution s = solve_riemann(L, R, water, air);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Regular);
    REQUIRE(s.left_wave == RiemannWave::Rarefaction);
    REQUIRE(s.right_wave == RiemannWave::Shock);
    check_rankine_hugoniot(R, {s.rho_star_right, s.u_star, s.p_star}, s.right_shock_speed(), air);
    const double c_star = sound_speed(water, {s.rho_star_left, s.u_star, s.p_star});
    check_fan(s, L, water, L.u - sound_speed(water, L), s.u_star - c_star, -1);
    // Pressure continuous and the contact moves with u*.
    CHECK(s.sample(s.u_star - 1e-6).p == s.sample(s.u_star + 1e-6).p);
  }
  SECTION("colliding liquid streams (gamma 6, Pinf 7000): two shocks") {
    const RiemannMaterial liquid{6.0, 7000.0};
    const PrimitiveState L{1.0, 20.0, 100.0}, R{1.2, -30.0, 500.0};
    const ExactRiemannSolution s = solve_riemann(L, R, liquid);
    REQUIRE(s.left_wave == RiemannWave::Shock);
    REQUIRE(s.right_wave == RiemannWave::Shock);
    check_rankine_hugoniot(L, {s.rho_star_left, s.u_star, s.p_star}, s.left_shock_speed(), liquid);
    check_rankine_hugoniot(R, {s.rho_star_right, s.u_star, s.p_star}, s.right_shock_speed(), liquid);
  }
  SECTION("liquid in tension, separating: two rarefactions down to P < 0") {
    const RiemannMaterial liquid{6.0, 7000.0};
    const PrimitiveState L{1.0, -10.0, 10.0}, R{1.0, 12.0, 20.0};
    const ExactRiemannSolution s = solve_riemann(L, R, liquid);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Regular);
    CHECK(s.p_star < 0.0);
    CHECK(s.p_star > -liquid.Pinf);
    const double cL = sound_speed(liquid, L), cR = sound_speed(liquid, R);
    check_fan(s, L, liquid, L.u - cL, s.u_star - sound_speed(liquid, {s.rho_star_left, 0.0, s.p_star}), -1);
    check_fan(s, R, liquid, s.u_star + sound_speed(liquid, {s.rho_star_right, 0.0, s.p_star}), R.u + cR, +1);
  }
  SECTION("mirror symmetry: swapping and reflecting the data mirrors the solution") {
    const RiemannMaterial water{4.4, 6e8}, air{1.4, 0.0};
    const PrimitiveState L{1000.0, 3.0, 1e9}, R{50.0, -1.0, 1e5};
    const ExactRiemannSolution a = solve_riemann(L, R, water, air);
    const ExactRiemannSolution b = solve_riemann({R.rho, -R.u, R.p}, {L.rho, -L.u, L.p}, air, water);
    CHECK(std::abs(a.p_star - b.p_star) <= 1e-12 * (a.p_star + water.Pinf));
    for (double xi : {-1500.0, -200.0, 0.0, 3.0, 400.0}) {
      const PrimitiveState wa = a.sample(xi), wb = b.sample(-xi);
      CHECK(std::abs(wa.rho - wb.rho) <= 1e-10 * wa.rho);
      CHECK(std::abs(wa.u + wb.u) <= 1e-10 * 2000.0);
    }
  }
}

TEST_CASE("Vacuum generation when the pressure-positivity condition fails", "[reference][riemann]") {
  SECTION("ideal gas, Toro's dry-region configuration") {
    const PrimitiveState L{1.0, -4.0, 0.4}, R{1.0, 4.0, 0.4};
    const double c = sound_speed(kAir, L);
    REQUIRE(R.u - L.u > 4.0 * c / (kAir.gamma - 1.0));
    const ExactRiemannSolution s = solve_riemann(L, R, kAir);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Cavitation);
    CHECK(s.p_star == 0.0);
    CHECK(std::isnan(s.u_star));
    // Vacuum fronts at u_L + 2c_L/(gamma-1) and u_R - 2c_R/(gamma-1).
    CHECK(std::abs(s.u_star_left - (L.u + 2.0 * c / 0.4)) <= 1e-14);
    CHECK(std::abs(s.u_star_right - (R.u - 2.0 * c / 0.4)) <= 1e-14);
    CHECK(s.rho_star_left == 0.0);
    const PrimitiveState mid = s.sample(0.0);
    CHECK(mid.rho == 0.0);
    CHECK(mid.p == 0.0);
    check_fan(s, L, kAir, L.u - c, s.u_star_left, -1);
    check_fan(s, R, kAir, s.u_star_right, R.u + c, +1);
    // Density goes continuously to zero at the front.
    CHECK(s.sample(s.u_star_left - 1e-6).rho < 1e-12);
  }
  SECTION("just below the threshold the star pressure tends to the floor continuously") {
    const double c = sound_speed(kAir, {1.0, 0.0, 0.4});
    const double crit = 4.0 * c / 0.4;
    const ExactRiemannSolution s = solve_riemann({1.0, -0.5 * crit * (1 - 1e-6), 0.4},
                                                 {1.0, 0.5 * crit * (1 - 1e-6), 0.4}, kAir);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Regular);
    CHECK(s.p_star > 0.0);
    CHECK(s.p_star < 1e-12);
  }
  SECTION("stiffened gas: the cavity is at P = -Pinf") {
    const RiemannMaterial liquid{6.0, 7000.0};
    const PrimitiveState L{1.0, -100.0, 10.0}, R{1.0, 100.0, 10.0};
    const ExactRiemannSolution s = solve_riemann(L, R, liquid);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Cavitation);
    CHECK(s.p_star == -liquid.Pinf);
    CHECK(s.sample(0.0).rho == 0.0);
    CHECK(s.sample(0.0).p == -liquid.Pinf);
    const double c = sound_speed(liquid, L);
    CHECK(std::abs(s.u_star_left - (L.u + 2.0 * c / 5.0)) <= 1e-12 * c);
  }
  SECTION("unequal Pinf: the cavity is at the higher floor, the stiffer side keeps its density") {
    const RiemannMaterial liquid{6.0, 7000.0}, gas{1.4, 0.0};
    const PrimitiveState L{1.0, -60.0, 10.0}, R{1.0, 10.0, 1.0};
    const ExactRiemannSolution s = solve_riemann(L, R, liquid, gas);
    REQUIRE(s.kind == ExactRiemannSolution::Kind::Cavitation);
    CHECK(s.p_star == 0.0);
    CHECK(s.rho_star_left > 0.0);
    CHECK(s.rho_star_right == 0.0);
    CHECK(s.u_star_left < s.u_star_right);
    // Left edge: constant state at P = 0 up to the edge, which moves with the liquid.
    const PrimitiveState edge = s.sample(s.u_star_left - 1e-9);
    CHECK(edge.p == 0.0);
    CHECK(edge.u == s.u_star_left);
    CHECK(s.sample(0.5 * (s.u_star_left + s.u_star_right)).rho == 0.0);
  }
}

TEST_CASE("One-sided vacuum: rarefaction front at u + 2c/(gamma-1)", "[reference][riemann]") {
  const PrimitiveState L{1.0, 0.5, 1.0}, vacuum{0.0, 0.0, 0.0};
  const double c = sound_speed(kAir, L);
  const ExactRiemannSolution s = solve_riemann(L, vacuum, kAir);
  REQUIRE(s.kind == ExactRiemannSolution::Kind::RightVacuum);
  CHECK(std::abs(s.u_star_left - (L.u + 2.0 * c / 0.4)) <= 1e-14);
  check_fan(s, L, kAir, L.u - c, s.u_star_left, -1);
  CHECK(s.sample(s.u_star_left + 1e-9).rho == 0.0);
  CHECK(s.sample(L.u - c - 1e-9).rho == L.rho);

  // Mirror image: vacuum on the left, front at u - 2c/(gamma-1).
  const ExactRiemannSolution m = solve_riemann(vacuum, {L.rho, -L.u, L.p}, kAir);
  REQUIRE(m.kind == ExactRiemannSolution::Kind::LeftVacuum);
  CHECK(std::abs(m.u_star_right + s.u_star_left) <= 1e-14);
  for (double xi : {-3.0, -1.0, 0.0, 1.0}) {
    CHECK(std::abs(m.sample(-xi).rho - s.sample(xi).rho) <= 1e-14);
    CHECK(std::abs(m.sample(-xi).u + s.sample(xi).u) <= 1e-14);
  }

  SECTION("stiffened gas expands to its floor P = -Pinf") {
    const RiemannMaterial liquid{6.0, 7000.0};
    const ExactRiemannSolution w = solve_riemann({1.0, 0.0, 0.0}, vacuum, liquid, liquid);
    CHECK(w.p_star == -liquid.Pinf);
    CHECK(std::abs(w.u_star_left - 2.0 * std::sqrt(6.0 * 7000.0) / 5.0) <= 1e-12 * 100.0);
    check_fan(w, {1.0, 0.0, 0.0}, liquid, -std::sqrt(6.0 * 7000.0), w.u_star_left, -1);
  }
}

TEST_CASE("Exact Riemann solver rejects invalid input", "[reference][riemann]") {
  CHECK_THROWS_AS(solve_riemann({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, kAir), std::invalid_argument);
  CHECK_THROWS_AS(solve_riemann({1.0, 0.0, -1.0}, {1.0, 0.0, 1.0}, kAir), std::invalid_argument);
  CHECK_THROWS_AS(solve_riemann({-1.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, kAir), std::invalid_argument);
  CHECK_THROWS_AS(solve_riemann({1.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, RiemannMaterial{1.0, 0.0}), std::invalid_argument);
  CHECK_NOTHROW(solve_riemann({1.0, 0.0, -1.0}, {1.0, 0.0, 1.0}, RiemannMaterial{6.0, 7000.0}));
}

TEST_CASE("riemann_material maps both EOS kinds", "[reference][riemann]") {
  const RiemannMaterial a = riemann_material(Eos{Polytropic{5.0 / 3.0}});
  const RiemannMaterial b = riemann_material(Eos{StiffenedGas{6.0, 7000.0, 3.0}});
  CHECK(a.gamma == 5.0 / 3.0);
  CHECK(a.Pinf == 0.0);
  CHECK(b.gamma == 6.0);
  CHECK(b.Pinf == 7000.0);
}
