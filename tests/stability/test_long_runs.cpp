// Long runs: a smooth periodic pulse (amplitude 0.02 on P = 5, no shocks) for 1e4 (fast) and
// 1e5 ([slow]) steps at N = 100, with Beam-Warming in the particle form and in the conservative
// form. Conserved sums: mass sum m (fixed masses: exact by construction), momentum sum m u,
// total energy sum m (e + u^2 / 2), and the volume sum m V against the box length (the particle
// form advances V by its own equation, so the particles' volumes need not tile the box).
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>

#include <fmt/format.h>

#include "StabilityRuns.hpp"

using namespace lpm;
using namespace lpm::stability;

namespace {

struct Drift {
  double energy = 0.0;    // |E - E0| / E0
  double momentum = 0.0;  // |sum m u| / (M c0), from 0
  double volume = 0.0;    // |sum m V - L| / L
  double amplitude = 0.0; // (max P - min P) / (initial max P - min P): the pulse must not grow
  bool valid = false;
  double seconds = 0.0;
};

Drift long_run(const char* form, long steps) {
  const ProblemSpec spec =
      problem("gaussian_pulse_1d.toml", {"particles.spacing=0.03", "scheme.method=beam_warming",
                                         fmt::format("scheme.form={}", form), "fluid.0.initial.amplitude=0.02"});
  Scene<1> scene = build_scene<1>(spec);
  Particles<1>& p = scene.particles;
  NativeStepper<1> stepper(scene.box, scene.boundary, scene.materials, native_options(spec));
  const Conserved c0 = conserved(p, scene.materials);
  auto range = [&] { return *std::max_element(p.P.begin(), p.P.end()) - *std::min_element(p.P.begin(), p.P.end()); };
  const double range0 = range();
  const double sound = sound_speed(scene.materials[0], 5.0, 100.0);
  const auto t0 = std::chrono::steady_clock::now();
  Drift d;
  d.valid = true;
  for (long n = 0; n < steps && d.valid; ++n) {
    stepper.prepare(p);
    stepper.step(p, stepper.stable_dt(p, 0.5));
    if (n % 1000 == 999) d.valid = all_valid(p, scene.materials) && stepper.counters().kept_old_state == 0;
  }
  d.valid = d.valid && all_valid(p, scene.materials) && stepper.counters().lowered_to_first_order == 0 &&
            stepper.counters().kept_old_state == 0;
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Conserved c = conserved(p, scene.materials);
  double volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) volume += p.m[i] * p.V[i];
  d.energy = std::abs(c.energy - c0.energy) / c0.energy;
  d.momentum = std::abs(c.momentum[0] - c0.momentum[0]) / (c0.mass * sound);
  d.volume = std::abs(volume - 3.0) / 3.0;
  d.amplitude = range() / range0;
  CHECK(c.mass == c0.mass);
  return d;
}

void report(const char* form, long steps, const Drift& d) {
  std::printf("long run %-12s %6ld steps: energy drift %.3e, momentum %.3e, volume %.3e, P range / initial %.4f, %.2f s\n",
              form, steps, d.energy, d.momentum, d.volume, d.amplitude, d.seconds);
}

}  // namespace

// Conservative form: mass, momentum and energy change by face fluxes that cancel in pairs, so
// only round-off accumulates. Measured relative energy drift 8.9e-14 after 1e4 steps and 9.0e-13
// after 1e5 (about 1e-17 per step, a few ulps of the 22.5 total), momentum 1e-20 of M c0, volume
// 3e-16 / 1.6e-15. Criteria: 10 times those (round-off, not an error budget: a conservation bug
// shows at the 1e-6 level of the particle form).
// Particle form: not conservative. Measured energy drift 3.3e-7 after 1e4 steps and 4.6e-7
// after 1e5, volume 1.2e-7 / 1.6e-7: the drift comes with the pulse's decay early on and levels
// off once the pulse is damped (P range 0.33 then 0.25 of the initial), so it does not grow
// with the steps. Bounds 3 times the measurements (1e-6 and 1.5e-6); the momentum stays at
// round-off (the pulse is symmetric); and the pressure range must not grow.
namespace {

// Runs both forms for `steps` steps and checks them against the bounds above.
struct DriftBounds {
  double conservative_energy, conservative_volume, particle_energy;
};

void check_long_runs(long steps, const DriftBounds& b) {
  const Drift c = long_run("conservative", steps);
  report("conservative", steps, c);
  REQUIRE(c.valid);
  CHECK(c.energy < b.conservative_energy);
  CHECK(c.momentum < 1e-18);
  CHECK(c.volume < b.conservative_volume);
  CHECK(c.amplitude <= 1.0);

  const Drift p = long_run("particle", steps);
  report("particle", steps, p);
  REQUIRE(p.valid);
  CHECK(p.energy < b.particle_energy);
  CHECK(p.momentum < 1e-16);
  CHECK(p.amplitude <= 1.0);
}

}  // namespace

TEST_CASE("Long runs: 1e4 steps of a smooth periodic pulse conserve what each form promises", "[stability][long]") {
  check_long_runs(10000, {1e-12, 3e-15, 1e-6});
}

TEST_CASE("Long runs: 1e5 steps of a smooth periodic pulse", "[stability][long][slow]") {
  check_long_runs(100000, {1e-11, 2e-14, 1.5e-6});
}
