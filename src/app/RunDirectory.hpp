#pragma once
// One run per output directory (issue 18). Before a run writes anything it claims its directory:
//   - a lock (flock on DIR/.lpm.lock, held for the run's lifetime, released by the kernel when
//     the process ends, so a crash leaves no stale lock): a second run into DIR is refused;
//   - the files of an earlier run (snapshot_*.h5, snapshots.xmf, summary.json, surface.csv,
//     dt_history.csv, last_good.h5, stop) refuse the run unless `overwrite`, which removes them
//     first, so that no snapshot of a longer earlier run is left beside the new ones;
//   - a restart (app/Restart.hpp) continues the run whose checkpoint is in DIR: it keeps the
//     first `kept_snapshots` snapshots, checkpoint.h5, surface.csv and dt_history.csv (whose
//     later rows the restart rewrites) and removes the rest of that run's files (later snapshots,
//     summary.json, last_good.h5, the stop file that ended it).
// The refusals are ConfigError (bad input: exit 2) naming the directory.
#include <filesystem>

namespace lpm {

class RunDirectory {
 public:
  // Creates dir if needed, takes its lock, and checks (or with overwrite clears) earlier files.
  RunDirectory(const std::filesystem::path& dir, bool overwrite);
  // A restart's claim (no refusal for the earlier run's files, which are its own).
  RunDirectory(const std::filesystem::path& dir, int kept_snapshots);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

 private:
  void lock(const std::filesystem::path& dir);
  int lock_fd_ = -1;
};

}  // namespace lpm
