#include "app/RunDirectory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "io/config/Reader.hpp"

namespace lpm {

namespace fs = std::filesystem;

namespace {

// What a run leaves in its directory (the lock file itself is not one).
bool run_file(const std::string& name) {
  if (name.starts_with("snapshot_") && (name.ends_with(".h5") || name.ends_with(".h5.tmp"))) return true;
  for (const char* f : {"snapshots.xmf", "summary.json", "surface.csv", "dt_history.csv", "last_good.h5", "checkpoint.h5",
                        "stop"})
    if (name == f || name == std::string(f) + ".tmp") return true;
  return false;
}

}  // namespace

void RunDirectory::lock(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError(fmt::format("cannot create the output directory {}: {}", dir.string(), ec.message()));
  const fs::path lock = dir / ".lpm.lock";
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw ConfigError(fmt::format("cannot create {}: {}", lock.string(), std::strerror(errno)));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw ConfigError(fmt::format("another lpm run is writing into {} (it holds {}); use another --output",
                                  dir.string(), lock.string()));
  }
}

RunDirectory::RunDirectory(const fs::path& dir, int kept_snapshots) {
  lock(dir);
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!run_file(name) || name == "checkpoint.h5" || name == "surface.csv" || name == "dt_history.csv" ||
        name == "snapshots.xmf")
      continue;
    int index = -1;
    if (name.ends_with(".h5") && std::sscanf(name.c_str(), "snapshot_%d.h5", &index) == 1 && index >= 0 &&
        index < kept_snapshots && name == fmt::format("snapshot_{:05d}.h5", index))
      continue;
    stale.push_back(entry.path());
  }
  for (const fs::path& f : stale) {
    fs::remove(f, ec);
    if (ec) throw ConfigError(fmt::format("--restart: cannot remove {}: {}", f.string(), ec.message()));
  }
}

RunDirectory::RunDirectory(const fs::path& dir, bool overwrite) {
  lock(dir);
  std::error_code ec;
  std::vector<fs::path> earlier;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (run_file(entry.path().filename().string())) earlier.push_back(entry.path());
  if (earlier.empty()) return;
  if (!overwrite) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw ConfigError(fmt::format("{} holds the files of an earlier run ({} of them, e.g. {}); use --overwrite to "
                                  "replace them, or another --output",
                                  dir.string(), earlier.size(), earlier.front().filename().string()));
  }
  for (const fs::path& f : earlier) {
    fs::remove(f, ec);
    if (ec) throw ConfigError(fmt::format("--overwrite: cannot remove {}: {}", f.string(), ec.message()));
  }
}

RunDirectory::~RunDirectory() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

}  // namespace lpm
