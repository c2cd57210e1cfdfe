#include "io/output/AtomicFile.hpp"

#include <fmt/format.h>
#include <fmt/std.h>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace lpm {

namespace fs = std::filesystem;

namespace {

// The registered temporary file's name; `registered` is set once the name is complete.
char registered_name[4096];
volatile std::sig_atomic_t registered = 0;

}  // namespace

TemporaryFileGuard::TemporaryFileGuard(const fs::path& tmp) {
  const std::string& name = tmp.native();
  registered = 0;
  std::atomic_signal_fence(std::memory_order_seq_cst);
  if (name.size() >= sizeof(registered_name)) return;  // not registered: a path this long is left to chance
  std::memcpy(registered_name, name.c_str(), name.size() + 1);
  std::atomic_signal_fence(std::memory_order_seq_cst);
  registered = 1;
}

TemporaryFileGuard::~TemporaryFileGuard() {
  registered = 0;
  std::atomic_signal_fence(std::memory_order_seq_cst);
}

void remove_registered_temporary() noexcept {
  if (registered) ::unlink(registered_name);
}

fs::path temporary_path(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

void require_parent_directory(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error(
        fmt::format("cannot write {}: directory {} does not exist", path, dir));
  }
}

void commit_temporary(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(
        fmt::format("cannot rename {} to {}: {}", tmp, path, ec.message()));
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  require_parent_directory(path);
  const fs::path tmp = temporary_path(path);
  const TemporaryFileGuard guard(tmp);
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  if (out == nullptr) {
    throw std::runtime_error(
        fmt::format("cannot create {}: {}", tmp, std::strerror(errno)));
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), out) == content.size();
  // fclose flushes, so its result decides too: a full disk shows up here.
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(err)));
  }
  commit_temporary(tmp, path);
}

}  // namespace lpm
