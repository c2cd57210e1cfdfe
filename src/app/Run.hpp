#pragma once
#include <filesystem>

#include "io/config/ProblemConfig.hpp"

namespace lpm {

// Runs a validated problem, writing snapshots, snapshots.xmf and summary.json into `output`.
// Returns the process exit code: 0 on success, 1 when the run went unstable (diagnostic printed,
// last good state kept as DIR/last_good.h5).
int run_problem(const ProblemSpec& spec, const std::filesystem::path& output);

// Library versions for `lpm info` and snapshot metadata.
std::vector<std::pair<std::string, std::string>> library_versions();
std::string code_version();
std::string git_revision();

}  // namespace lpm
