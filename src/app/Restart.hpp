#pragma once
// Continuing a run from its checkpoint: `lpm run PROBLEM --restart DIR/checkpoint.h5` (issue 18).
// The restarted run continues in DIR (app/RunDirectory.hpp keeps the snapshots written before
// the checkpoint), with the checkpoint's particles, time, step count and conservation totals at
// t = 0. The problem must be the checkpoint's: only time.end_time, time.max_steps and output.*
// may differ (to extend a run or change what it writes); any other key is exit 2.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/config/ProblemConfig.hpp"
#include "io/output/Checkpoint.hpp"

namespace lpm {

// Keys whose change a restart allows.
bool restart_may_change(const std::string& key);

// Throws ConfigError naming the first key whose value differs between the problem and the
// checkpoint's resolved keys (or is present in one only), unless restart_may_change(key).
void require_same_problem(const ProblemSpec& spec, const std::vector<std::pair<std::string, std::string>>& checkpoint_keys,
                          const std::string& checkpoint);

// Reads the checkpoint for the problem: ConfigError (exit 2) for a file that is not a usable
// checkpoint of this problem and dimension, with the reason.
template <int D>
Checkpoint<D> read_restart(const ProblemSpec& spec, const std::filesystem::path& file);

// Rewrites the CSV `file` (if it exists) keeping its header and the rows whose first column is
// below t: the rows a restart from t writes again.
void keep_rows_before(const std::filesystem::path& file, double t);

}  // namespace lpm
