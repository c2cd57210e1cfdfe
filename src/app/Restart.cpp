#include "app/Restart.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "io/output/AtomicFile.hpp"

namespace lpm {

namespace fs = std::filesystem;

bool restart_may_change(const std::string& key) {
  return key == "time.end_time" || key == "time.max_steps" || key.starts_with("output.");
}

void require_same_problem(const ProblemSpec& spec, const std::vector<std::pair<std::string, std::string>>& checkpoint_keys,
                          const std::string& checkpoint) {
  std::map<std::string, std::string> theirs(checkpoint_keys.begin(), checkpoint_keys.end());
  std::map<std::string, std::string> ours;
  for (const ResolvedKey& k : spec.resolved) ours[k.path] = k.value;
  auto differs = [&](const std::string& key, const std::string& here, const std::string& there) {
    throw ConfigError(fmt::format("{}: {} is {} here but {} in the checkpoint {}; a restart continues the same problem "
                                  "(only time.end_time, time.max_steps and output.* may change)",
                                  spec.path, key, here, there, checkpoint));
  };
  for (const auto& [key, value] : ours) {
    if (restart_may_change(key)) continue;
    const auto it = theirs.find(key);
    if (it == theirs.end()) differs(key, value, "not set");
    if (it->second != value) differs(key, value, it->second);
  }
  for (const auto& [key, value] : theirs)
    if (!restart_may_change(key) && !ours.contains(key)) differs(key, "not set", value);
}

template <int D>
Checkpoint<D> read_restart(const ProblemSpec& spec, const fs::path& file) {
  Checkpoint<D> c;
  try {
    c = read_checkpoint<D>(file);
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("--restart: {}", e.what()));
  }
  require_same_problem(spec, c.scheme_parameters, file.string());
  for (const std::int32_t m : c.particles.material)
    if (m >= static_cast<std::int32_t>(spec.fluids.size()))
      throw ConfigError(fmt::format("--restart {}: a particle has material {}, the problem has {} fluid objects",
                                    file.string(), m, spec.fluids.size()));
  return c;
}

void keep_rows_before(const fs::path& file, double t) {
  std::ifstream in(file);
  if (!in) return;
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || (!line.empty() && std::strtod(line.c_str(), nullptr) < t)) kept += line + "\n";
    header = false;
  }
  write_file_atomically(file, kept);
}

template Checkpoint<1> read_restart<1>(const ProblemSpec&, const fs::path&);
template Checkpoint<2> read_restart<2>(const ProblemSpec&, const fs::path&);
template Checkpoint<3> read_restart<3>(const ProblemSpec&, const fs::path&);

}  // namespace lpm
