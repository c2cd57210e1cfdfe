#pragma once
// Whole-file writes that a crash cannot leave half done: the content goes to `path.tmp`,
// which is then renamed over `path` (rename is atomic within one file system).
#include <filesystem>
#include <string_view>

namespace lpm {

// The temporary name used while `path` is being written.
std::filesystem::path temporary_path(const std::filesystem::path& path);

// Throws std::runtime_error naming `path` if the directory is missing or any write fails;
// on failure no temporary file is left behind and an existing `path` is untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Renames `tmp` over `path`; on failure removes `tmp` and throws std::runtime_error.
void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path);

// Throws std::runtime_error naming `path` unless the directory that will hold it exists.
void require_parent_directory(const std::filesystem::path& path);

// The temporary file being written, for a signal handler that must exit at once without leaving
// it: registered for the guard's lifetime (one at a time; writes are not concurrent).
class TemporaryFileGuard {
 public:
  explicit TemporaryFileGuard(const std::filesystem::path& tmp);
  ~TemporaryFileGuard();
  TemporaryFileGuard(const TemporaryFileGuard&) = delete;
  TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;
};
// Removes the registered temporary file, if any. Async-signal-safe (unlink only).
void remove_registered_temporary() noexcept;

}  // namespace lpm
