#pragma once
// Clean stops of a run (issue 18). A run ends after its current step, writes the snapshot of that
// time and summary.json with status "interrupted", and exits 3, when
//   - SIGINT or SIGTERM arrives (a second one exits at once with 128 + the signal's number,
//     removing the temporary file being written, so no .tmp is left);
//   - the wall time given by `lpm run --wall-time SECONDS` has passed;
//   - the file DIR/stop exists (DIR the run's output directory).
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

namespace lpm {

// The handlers for SIGINT and SIGTERM; idempotent.
void install_stop_handlers();

class StopConditions {
 public:
  // wall_seconds <= 0: no wall-time limit.
  StopConditions(const std::filesystem::path& dir, double wall_seconds);
  // Why the run should stop now, or nullopt. Checks the stop file at most every 0.2 s.
  std::optional<std::string> reason();

 private:
  std::filesystem::path stop_file_;
  double wall_seconds_;
  std::chrono::steady_clock::time_point start_, last_file_check_;
};

}  // namespace lpm
