#pragma once
// HDF5 snapshots: one file per output, `DIR/snapshot_NNNNN.h5`, layout
//
//   /                 attributes time (double), step (int64), dimension (int32),
//                     snapshot_index (int32), format_version (int32)
//   /particles/       position (N x 3 double, zero-padded below 3D), id (int64), mass (double),
//                     and the requested optional datasets:
//                     velocity (N x 3 double, zero-padded), pressure, density, specific_volume,
//                     internal_energy (double), material (int32), extra scalar fields (double)
//   /run/             problem_text (dataset, UTF-8 string: the full problem file),
//                     attributes problem_path, code_version, git_revision (strings)
//   /run/library_versions/   one string attribute per library
//   /run/scheme_parameters/  one string attribute per parameter
//
// Every file is built in memory, written to `snapshot_NNNNN.h5.tmp` and renamed when complete,
// so a crash or a full disk never leaves a truncated snapshot under the final name. Independent of the EOS: the caller passes
// the internal energy.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "particles/Particles.hpp"

namespace lpm {

struct RunMetadata {
  std::string problem_text;  // the problem file as read
  std::string problem_path;
  std::string code_version;
  std::string git_revision;
  std::vector<std::pair<std::string, std::string>> library_versions;   // (library, version)
  std::vector<std::pair<std::string, std::string>> scheme_parameters;  // (name, value)
};

// How a dataset under /particles is stored; `components` is 3 for vectors, 1 for scalars.
struct SnapshotFieldLayout {
  int components;
  bool integer;
  int bytes;  // per component
};

// The layout of a built-in field ("position", "velocity", "id", "material", ...); any other
// name is an extra scalar double field.
SnapshotFieldLayout snapshot_field_layout(std::string_view name);

// What was written: enough for XdmfSeries to describe the file.
struct SnapshotRecord {
  std::string file_name;  // name only, relative to the output directory
  double time = 0.0;
  long step = 0;
  int index = 0;
  std::size_t particle_count = 0;
  std::vector<std::string> fields;  // datasets under /particles besides position, in file order
};

// "snapshot_NNNNN.h5" (at least five digits); throws std::invalid_argument if index < 0.
std::string snapshot_file_name(int index);

// A group of named values added to a file at the root (a checkpoint's /checkpoint): scalar
// attributes (double, int64, string) and 1D datasets (double, int64).
struct SnapshotAppendix {
  std::string group;
  std::vector<std::pair<std::string, double>> doubles;
  std::vector<std::pair<std::string, std::int64_t>> integers;
  std::vector<std::pair<std::string, std::string>> strings;
  std::vector<std::pair<std::string, std::vector<double>>> double_arrays;
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> integer_arrays;
};

// Writes `file` atomically (built in memory, then written by write_file_atomically). `fields` selects the optional datasets: "velocity", "pressure",
// "density", "specific_volume", "internal_energy", "material", or the name of an entry of
// `extra_fields`; "position", "id" and "mass" are always written and may be listed too.
// `internal_energy` must have one value per particle if requested (it may be empty otherwise).
// Throws std::invalid_argument for unknown field names or wrongly sized arrays, and
// std::runtime_error naming the file if the directory is missing or HDF5 reports an error;
// in both cases nothing is left on disk.
template <int D>
SnapshotRecord write_snapshot(
    const std::filesystem::path& file, const Particles<D>& particles,
    std::span<const double> internal_energy, double time, long step, int index,
    const RunMetadata& metadata, const std::vector<std::string>& fields,
    const std::vector<std::pair<std::string, std::span<const double>>>& extra_fields = {});

// The bytes write_snapshot writes and its record, with `appendix` added and the first
// `userblock` bytes (0, or a power of two >= 512) left free for the caller (HDF5's user block:
// readers skip it). For checkpoints (Checkpoint.hpp). Throws as write_snapshot does.
struct SnapshotImage {
  std::vector<char> bytes;
  SnapshotRecord record;
};
template <int D>
SnapshotImage snapshot_image(
    const std::filesystem::path& file, const Particles<D>& particles,
    std::span<const double> internal_energy, double time, long step, int index,
    const RunMetadata& metadata, const std::vector<std::string>& fields,
    const std::vector<std::pair<std::string, std::span<const double>>>& extra_fields = {},
    const SnapshotAppendix* appendix = nullptr, std::size_t userblock = 0);

// The HDF5 library version in use, e.g. "1.10.8", for RunMetadata::library_versions.
std::string hdf5_version();

}  // namespace lpm
