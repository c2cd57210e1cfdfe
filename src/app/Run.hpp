#pragma once
#include <filesystem>

#include "forms/Registry.hpp"
#include "io/config/ProblemConfig.hpp"
#include "time/NativeStepper.hpp"

namespace lpm {

// Runs a validated problem, writing snapshots, snapshots.xmf and summary.json into `output`.
// Returns the process exit code: 0 on success, 1 when the run went unstable (diagnostic printed,
// last good state kept as DIR/last_good.h5), 3 when it was stopped on request (app/Stop.hpp:
// SIGINT, SIGTERM, the wall time passed, or DIR/stop) after writing that time's snapshot.
// Refuses (ConfigError) a directory another run is writing into, or one holding an earlier
// run's files unless `overwrite` (app/RunDirectory.hpp).
struct RunControls {
  double wall_seconds = 0.0;  // > 0: stop cleanly after this much wall time (lpm run --wall-time)
  bool overwrite = false;     // replace an earlier run's files in the directory (lpm run --overwrite)
  std::filesystem::path restart;  // continue from this checkpoint (lpm run --restart; app/Restart.hpp)
  double max_memory = 0.0;        // bytes a run may need by memory_estimate (0: the available memory)
};

// What a problem will need, from its geometry, lattices and densities, before any particle is
// built: the particle count (scene/Setup.hpp) and the bytes from measured peaks per particle
// (docs/performance.md: up to 8 KiB in 3D, 2.5 KiB in 2D, 1 KiB in 1D, plus ARKODE's stage vectors).
struct MemoryEstimate {
  double particles = 0.0;
  double bytes = 0.0;
  double limit = 0.0;  // the bytes allowed (--max-memory, else the machine's available memory)
};
MemoryEstimate memory_estimate(const ProblemSpec& spec, double max_memory = 0.0);
// The estimate; throws ConfigError (exit 2) when it exceeds its limit, naming both.
MemoryEstimate require_memory(const ProblemSpec& spec, double max_memory = 0.0);
int run_problem(const ProblemSpec& spec, const std::filesystem::path& output, const RunControls& controls = {});

// The checks `run` makes before writing anything, beyond the problem file's own validation:
// the estimated memory fits (require_memory), the initial states are valid and the requested
// reference exists. Throws ConfigError; returns the memory estimate it checked.
MemoryEstimate validate_run(const ProblemSpec& spec, double max_memory = 0.0);

// The native stepper's options as the problem file sets them.
NativeOptions native_options(const ProblemSpec& spec);
// The options of the problem's form (forms/Registry.hpp) as ARKODE runs take them.
FormOptions form_options(const ProblemSpec& spec);

// Writes the problem's reference solution at time t, sampled at `points` equally spaced
// positions along x through the box centre, as CSV (x,density,velocity,pressure; velocity is
// the x component). Throws ConfigError when the problem has no reference.
void write_reference_csv(const ProblemSpec& spec, double t, int points, const std::filesystem::path& file);

// Library versions for `lpm info` and snapshot metadata.
std::vector<std::pair<std::string, std::string>> library_versions();
std::string code_version();
std::string git_revision();

}  // namespace lpm
