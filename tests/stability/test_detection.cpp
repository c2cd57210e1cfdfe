// The `lpm` command past the stability limit: it must stop with exit code 1, a failure message
// naming step, time and particle, summary.json status "failed", a valid DIR/last_good.h5, and the
// snapshots written before the failure intact -- never a finished run full of garbage.
#include <catch2/catch.hpp>

#include <hdf5.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../output/TempDir.hpp"

namespace fs = std::filesystem;

namespace {

struct Cli {
  int exit_code = -1;
  std::string log, summary;
};

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Cli run_lpm(const std::string& problem, const std::vector<std::string>& sets, const fs::path& dir) {
  std::string command = fmt::format("'{}' run '{}/{}'", LPM_BINARY, LPM_PROBLEMS_DIR, problem);
  for (const auto& s : sets) command += fmt::format(" --set '{}'", s);
  command += fmt::format(" --output '{}' > '{}' 2>&1", (dir / "out").string(), (dir / "log.txt").string());
  const int status = std::system(command.c_str());
  Cli r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.log = slurp(dir / "log.txt");
  r.summary = slurp(dir / "out" / "summary.json");
  return r;
}

// Every dataset of /particles finite; P > 0 and rho > 0 where present; the root `time` attribute.
struct Snapshot {
  bool readable = false, finite = true, positive = true;
  double time = -1.0;
};

Snapshot read_snapshot(const fs::path& file) {
  Snapshot s;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return s;
  s.readable = true;
  const hid_t a = H5Aopen_by_name(f, ".", "time", H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    H5Aread(a, H5T_NATIVE_DOUBLE, &s.time);
    H5Aclose(a);
  }
  for (const char* name : {"position", "velocity", "pressure", "density", "specific_volume", "internal_energy"}) {
    const std::string path = std::string("/particles/") + name;
    if (H5Lexists(f, path.c_str(), H5P_DEFAULT) <= 0) continue;
    const hid_t set = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(set);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    if (H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) s.readable = false;
    for (double x : v) {
      s.finite = s.finite && std::isfinite(x);
      if (std::string(name) == "pressure" || std::string(name) == "density") s.positive = s.positive && x > 0.0;
    }
    H5Sclose(space);
    H5Dclose(set);
  }
  H5Fclose(f);
  return s;
}

// The checks every unstable run must pass; `snapshots_before` snapshot files must be there,
// readable, finite and at times up to the failure.
void check_failed_cleanly(const Cli& r, const fs::path& out, int snapshots_before) {
  INFO(r.log);
  CHECK(r.exit_code == 1);
  CHECK(r.log.find("lpm: error:") != std::string::npos);
  CHECK(r.log.find("step") != std::string::npos);
  CHECK(r.log.find("t = ") != std::string::npos);
  CHECK(r.log.find("particle") != std::string::npos);
  CHECK(r.summary.find("\"status\": \"failed\"") != std::string::npos);
  CHECK(r.summary.find("\"failure\"") != std::string::npos);
  const Snapshot last = read_snapshot(out / "last_good.h5");
  CHECK(last.readable);
  CHECK(last.finite);
  CHECK(last.positive);
  for (int k = 0; k < snapshots_before; ++k) {
    const Snapshot s = read_snapshot(out / fmt::format("snapshot_{:05d}.h5", k));
    INFO("snapshot " << k);
    CHECK(s.readable);
    CHECK(s.finite);
    CHECK(s.positive);
    CHECK(s.time <= last.time);
  }
  CHECK(!fs::exists(out / fmt::format("snapshot_{:05d}.h5", snapshots_before)));
}

const std::vector<std::string> kPulse{"particles.spacing=0.01", "time.end_time=0.04",
                                      "output.times=[0.01, 0.02, 0.03, 0.04]", "reference.grid_cells=1024",
                                      "output.progress_seconds=0"};

std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

}  // namespace

// A fixed step 35 times the CFL step (dt = 5e-3 against 1.4e-4 at CFL 0.5): the first step
// already has no valid first-order update for some particles. Before the Run.cpp check on
// kept_old_state this run "finished" with exit code 0 and P up to 3e299 in its snapshots.
TEST_CASE("lpm run with an absurd fixed time.dt fails cleanly (native upwind)", "[stability][detection]") {
  lpm::test::TempDir tmp;
  const Cli r = run_lpm("gaussian_pulse_1d.toml", with(kPulse, {"scheme.method=upwind", "time.dt=5e-3"}), tmp.path());
  check_failed_cleanly(r, tmp.path() / "out", 1);
}

// Beam-Warming at CFL 1, just past its limit (0.98 measured): the oscillations at the shocks
// grow near t = 0.032 (step 118), so the snapshots at 0, 0.01, 0.02 and 0.03 are written and must stay intact.
TEST_CASE("lpm run past the stable CFL fails cleanly and keeps the earlier snapshots (beam_warming at CFL 1)",
          "[stability][detection]") {
  lpm::test::TempDir tmp;
  const Cli r = run_lpm("gaussian_pulse_1d.toml", with(kPulse, {"scheme.method=beam_warming", "time.cfl=1.0"}), tmp.path());
  check_failed_cleanly(r, tmp.path() / "out", 4);
}

// ARKODE with an absurd fixed step: a stage state (SUNDIALS 6.4) or an accepted state (7.x, checked
// by check_state) goes invalid, the step is retried at a quarter size until ARKODE gives up; the
// diagnostic names the first invalid particle of the last refused state.
TEST_CASE("lpm run with an absurd fixed time.dt fails cleanly (ARKODE SSP-RK3)", "[stability][detection][arkode]") {
  lpm::test::TempDir tmp;
  const Cli r = run_lpm("gaussian_pulse_1d.toml",
                        with(kPulse, {"scheme.method=upwind", "time.integrator=arkode", "time.dt=5e-3"}), tmp.path());
  check_failed_cleanly(r, tmp.path() / "out", 1);
}
