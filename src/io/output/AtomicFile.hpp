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

}  // namespace lpm
