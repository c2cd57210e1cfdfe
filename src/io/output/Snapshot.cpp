#include "io/output/Snapshot.hpp"

#include <fmt/format.h>
#include <fmt/std.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <system_error>

#include "io/output/AtomicFile.hpp"

namespace lpm {

namespace fs = std::filesystem;

namespace {

constexpr int kFormatVersion = 1;

constexpr std::array<std::string_view, 3> kAlwaysWritten = {"position", "id", "mass"};
constexpr std::array<std::string_view, 6> kOptional = {
    "velocity", "pressure", "density", "specific_volume", "internal_energy", "material"};

bool is_one_of(std::string_view name, std::span<const std::string_view> names) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The particle state flattened to what goes on disk, independent of D.
struct SnapshotArrays {
  int dimension;
  std::size_t count;
  std::vector<double> position;  // count x 3
  std::vector<double> velocity;  // count x 3, empty unless requested
  std::vector<double> density;   // empty unless requested
  std::span<const double> specific_volume, pressure, mass, internal_energy;
  std::span<const std::int64_t> id;
  std::span<const std::int32_t> material;
  std::vector<std::pair<std::string, std::span<const double>>> extra;  // requested only
};

// HDF5 reports errors on a per-thread stack; we print nothing automatically and put the
// innermost and outermost descriptions into our exception instead.
std::string take_hdf5_error_stack() {
  std::vector<std::string> descriptions;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(e->desc ? e->desc : "");
        return 0;
      },
      &descriptions);
  H5Eclear2(H5E_DEFAULT);
  if (descriptions.empty()) return "no HDF5 error detail";
  if (descriptions.size() == 1) return descriptions.front();
  return descriptions.front() + ": " + descriptions.back();
}

// Owns one HDF5 identifier. close() reports failure (closing the file is when data is flushed);
// the destructor only runs on the error path, where a second failure adds nothing.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  herr_t close() {
    const herr_t status = close_(id_);
    id_ = -1;
    return status;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

class SnapshotFileWriter {
 public:
  explicit SnapshotFileWriter(fs::path reported_name) : name_(std::move(reported_name)) {}

  // A file in memory only; `path` names it for HDF5 (nothing is created there).
  // `userblock` > 0 leaves that many bytes at the start of the file to the caller.
  Handle create_memory_file(const fs::path& path, std::size_t userblock) const {
    Handle access = opened(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating a file access list");
    constexpr std::size_t grow_by = std::size_t(1) << 20;
    check(H5Pset_fapl_core(access.get(), grow_by, /*backing_store=*/0), "selecting the in-memory driver");
    Handle creation = opened(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "creating a file creation list");
    if (userblock > 0) check(H5Pset_userblock(creation.get(), userblock), "reserving the user block");
    return opened(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()), H5Fclose,
                  "creating the file");
  }

  Handle create_group(hid_t parent, const char* name) const {
    return opened(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                  fmt::format("creating group {}", name));
  }

  template <class T>
  void scalar_attribute(hid_t parent, const char* name, hid_t file_type, hid_t memory_type,
                        const T& value) const {
    Handle space = opened(H5Screate(H5S_SCALAR), H5Sclose, "creating a dataspace");
    Handle attr = opened(
        H5Acreate2(parent, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
        fmt::format("creating attribute {}", name));
    check(H5Awrite(attr.get(), memory_type, &value), fmt::format("writing attribute {}", name));
    check(attr.close(), fmt::format("closing attribute {}", name));
  }

  void string_attribute(hid_t parent, const char* name, const std::string& value) const {
    Handle type = string_type();
    const char* text = value.c_str();
    scalar_attribute(parent, name, type.get(), type.get(), text);
  }

  void string_dataset(hid_t parent, const char* name, const std::string& value) const {
    Handle type = string_type();
    Handle space = opened(H5Screate(H5S_SCALAR), H5Sclose, "creating a dataspace");
    Handle set = opened(H5Dcreate2(parent, name, type.get(), space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT),
                        H5Dclose, fmt::format("creating dataset {}", name));
    const char* text = value.c_str();
    check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text),
          fmt::format("writing dataset {}", name));
    check(set.close(), fmt::format("closing dataset {}", name));
  }

  // A count x components array (rank 1 when components == 1).
  void array_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t memory_type,
                     std::size_t count, int components, const void* data) const {
    const std::array<hsize_t, 2> dims = {count, static_cast<hsize_t>(components)};
    Handle space = opened(H5Screate_simple(components == 1 ? 1 : 2, dims.data(), nullptr),
                          H5Sclose, "creating a dataspace");
    Handle set = opened(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT),
                        H5Dclose, fmt::format("creating dataset {}", name));
    // An empty dataset has nothing to write, and HDF5 rejects a null buffer.
    if (count > 0) {
      check(H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
            fmt::format("writing dataset {}", name));
    }
    check(set.close(), fmt::format("closing dataset {}", name));
  }

  void doubles(hid_t parent, const std::string& name, std::span<const double> values,
               int components = 1) const {
    array_dataset(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  values.size() / static_cast<std::size_t>(components), components,
                  values.data());
  }

  void check(herr_t status, const std::string& what) const {
    if (status < 0) fail(what);
  }

 private:
  Handle opened(hid_t id, herr_t (*close)(hid_t), const std::string& what) const {
    if (id < 0) fail(what);
    return Handle(id, close);
  }

  Handle string_type() const {
    Handle type = opened(H5Tcopy(H5T_C_S1), H5Tclose, "creating a string type");
    check(H5Tset_size(type.get(), H5T_VARIABLE), "creating a string type");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "creating a string type");
    return type;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(
        fmt::format("cannot write snapshot {}: {} failed ({})", name_, what,
                    take_hdf5_error_stack()));
  }

  fs::path name_;
};

void write_metadata(const SnapshotFileWriter& w, hid_t root, const RunMetadata& metadata) {
  Handle run = w.create_group(root, "run");
  w.string_dataset(run.get(), "problem_text", metadata.problem_text);
  w.string_attribute(run.get(), "problem_path", metadata.problem_path);
  w.string_attribute(run.get(), "code_version", metadata.code_version);
  w.string_attribute(run.get(), "git_revision", metadata.git_revision);
  for (const auto& [group_name, entries] :
       {std::pair{"library_versions", &metadata.library_versions},
        std::pair{"scheme_parameters", &metadata.scheme_parameters}}) {
    Handle group = w.create_group(run.get(), group_name);
    for (const auto& [key, value] : *entries) w.string_attribute(group.get(), key.c_str(), value);
    w.check(group.close(), fmt::format("closing group {}", group_name));
  }
  w.check(run.close(), "closing group run");
}

void write_particles(const SnapshotFileWriter& w, hid_t root, const SnapshotArrays& a,
                     const std::vector<std::string>& fields) {
  Handle group = w.create_group(root, "particles");
  const hid_t g = group.get();
  w.doubles(g, "position", a.position, 3);
  for (const std::string& name : fields) {
    if (name == "id") {
      w.array_dataset(g, name, H5T_STD_I64LE, H5T_NATIVE_INT64, a.count, 1, a.id.data());
    } else if (name == "material") {
      w.array_dataset(g, name, H5T_STD_I32LE, H5T_NATIVE_INT32, a.count, 1, a.material.data());
    } else if (name == "velocity") {
      w.doubles(g, name, a.velocity, 3);
    } else if (name == "mass") {
      w.doubles(g, name, a.mass);
    } else if (name == "pressure") {
      w.doubles(g, name, a.pressure);
    } else if (name == "density") {
      w.doubles(g, name, a.density);
    } else if (name == "specific_volume") {
      w.doubles(g, name, a.specific_volume);
    } else if (name == "internal_energy") {
      w.doubles(g, name, a.internal_energy);
    } else {
      const auto extra = std::find_if(a.extra.begin(), a.extra.end(),
                                      [&](const auto& e) { return e.first == name; });
      w.doubles(g, name, extra->second);
    }
  }
  w.check(group.close(), "closing group particles");
  // The XDMF series' Polyvertex topology (Xdmf.hpp): cell k is particle k. Readers of a
  // particle set need no cells, but meshio's XDMF reader needs a connectivity array.
  Handle topology = w.create_group(root, "topology");
  std::vector<std::int64_t> vertices(a.count);
  for (std::size_t k = 0; k < a.count; ++k) vertices[k] = static_cast<std::int64_t>(k);
  w.array_dataset(topology.get(), "vertices", H5T_STD_I64LE, H5T_NATIVE_INT64, a.count, 1, vertices.data());
  w.check(topology.close(), "closing group topology");
}

void write_appendix(const SnapshotFileWriter& w, hid_t root, const SnapshotAppendix& a) {
  Handle group = w.create_group(root, a.group.c_str());
  const hid_t g = group.get();
  for (const auto& [name, value] : a.doubles)
    w.scalar_attribute(g, name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, value);
  for (const auto& [name, value] : a.integers)
    w.scalar_attribute(g, name.c_str(), H5T_STD_I64LE, H5T_NATIVE_INT64, value);
  for (const auto& [name, value] : a.strings) w.string_attribute(g, name.c_str(), value);
  for (const auto& [name, values] : a.double_arrays) w.doubles(g, name, values);
  for (const auto& [name, values] : a.integer_arrays)
    w.array_dataset(g, name, H5T_STD_I64LE, H5T_NATIVE_INT64, values.size(), 1, values.data());
  w.check(group.close(), fmt::format("closing group {}", a.group));
}

// The file is built in memory (HDF5's core driver without a backing store) and its image written
// by write_file_atomically: HDF5 never writes to the disk itself. A full disk is then one failed
// write of ours, reported and cleaned up; HDF5 writing its own file there failed inside H5Fclose
// and left a half-closed file that its exit handlers crashed on (SIGSEGV in H5F__close_cb).
std::vector<char> hdf5_image(const fs::path& file, const SnapshotArrays& arrays, double time, long step, int index,
                             const RunMetadata& metadata, const std::vector<std::string>& fields,
                             const SnapshotAppendix* appendix, std::size_t userblock) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const SnapshotFileWriter w(file);
  Handle h5 = w.create_memory_file(file, userblock);
  const hid_t root = h5.get();
  const auto step64 = static_cast<std::int64_t>(step);
  const auto dimension = static_cast<std::int32_t>(arrays.dimension);
  const auto index32 = static_cast<std::int32_t>(index);
  const auto format_version = static_cast<std::int32_t>(kFormatVersion);
  w.scalar_attribute(root, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, time);
  w.scalar_attribute(root, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, step64);
  w.scalar_attribute(root, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32, dimension);
  w.scalar_attribute(root, "snapshot_index", H5T_STD_I32LE, H5T_NATIVE_INT32, index32);
  w.scalar_attribute(root, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT32, format_version);
  write_particles(w, root, arrays, fields);
  write_metadata(w, root, metadata);
  if (appendix) write_appendix(w, root, *appendix);
  w.check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flushing the file");
  const ssize_t size = H5Fget_file_image(root, nullptr, 0);
  if (size < 0) w.check(-1, "sizing the file image");
  std::vector<char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(root, image.data(), image.size()) != size) w.check(-1, "copying the file image");
  w.check(h5.close(), "closing the file");
  return image;
}

void require_size(const fs::path& file, std::string_view what, std::size_t size,
                  std::size_t count) {
  if (size != count) {
    throw std::invalid_argument(fmt::format("cannot write snapshot {}: {} has {} values for {} particles",
                                            file, what, size, count));
  }
}

// The datasets to write besides position, in file order; validates names.
std::vector<std::string> selected_fields(
    const fs::path& file, const std::vector<std::string>& requested,
    const std::vector<std::pair<std::string, std::span<const double>>>& extra_fields) {
  for (std::size_t k = 0; k < extra_fields.size(); ++k) {
    const std::string& name = extra_fields[k].first;
    if (name.empty() || name == "." || name.find('/') != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("cannot write snapshot {}: invalid field name '{}'", file, name));
    }
    if (is_one_of(name, kAlwaysWritten) || is_one_of(name, kOptional)) {
      throw std::invalid_argument(fmt::format(
          "cannot write snapshot {}: extra field '{}' has the name of a built-in field", file, name));
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (extra_fields[j].first == name) {
        throw std::invalid_argument(
            fmt::format("cannot write snapshot {}: extra field '{}' given twice", file, name));
      }
    }
  }
  std::vector<std::string> fields = {"id", "mass"};
  for (const std::string& name : requested) {
    if (name == "position" || std::find(fields.begin(), fields.end(), name) != fields.end()) continue;
    const bool extra = std::any_of(extra_fields.begin(), extra_fields.end(),
                                   [&](const auto& e) { return e.first == name; });
    if (!extra && !is_one_of(name, kOptional)) {
      std::string valid = fmt::format("{}", fmt::join(kOptional, ", "));
      for (const auto& e : extra_fields) valid += ", " + e.first;
      throw std::invalid_argument(fmt::format(
          "cannot write snapshot {}: unknown field '{}' (valid: {})", file, name, valid));
    }
    fields.push_back(name);
  }
  return fields;
}

bool contains(const std::vector<std::string>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

SnapshotFieldLayout snapshot_field_layout(std::string_view name) {
  if (name == "position" || name == "velocity") return {3, false, 8};
  if (name == "id") return {1, true, 8};
  if (name == "material") return {1, true, 4};
  return {1, false, 8};
}

std::string snapshot_file_name(int index) {
  if (index < 0) throw std::invalid_argument(fmt::format("negative snapshot index {}", index));
  return fmt::format("snapshot_{:05d}.h5", index);
}

std::string hdf5_version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return fmt::format("{}.{}.{}", major, minor, release);
}

template <int D>
SnapshotImage snapshot_image(
    const fs::path& file, const Particles<D>& particles, std::span<const double> internal_energy,
    double time, long step, int index, const RunMetadata& metadata,
    const std::vector<std::string>& requested,
    const std::vector<std::pair<std::string, std::span<const double>>>& extra_fields,
    const SnapshotAppendix* appendix, std::size_t userblock) {
  static_assert(D >= 1 && D <= 3);
  const std::size_t n = particles.size();
  require_size(file, "velocity", particles.u.size(), n);
  require_size(file, "specific volume", particles.V.size(), n);
  require_size(file, "pressure", particles.P.size(), n);
  require_size(file, "mass", particles.m.size(), n);
  require_size(file, "id", particles.id.size(), n);
  require_size(file, "material", particles.material.size(), n);
  const std::vector<std::string> fields = selected_fields(file, requested, extra_fields);

  SnapshotArrays arrays{D, n, std::vector<double>(3 * n, 0.0), {}, {}, particles.V, particles.P,
                        particles.m, internal_energy, particles.id, particles.material, {}};
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < D; ++d) arrays.position[3 * i + d] = particles.x[i][d];
  }
  if (contains(fields, "velocity")) {
    arrays.velocity.assign(3 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < D; ++d) arrays.velocity[3 * i + d] = particles.u[i][d];
    }
  }
  if (contains(fields, "density")) {
    arrays.density.resize(n);
    std::transform(particles.V.begin(), particles.V.end(), arrays.density.begin(),
                   [](double V) { return 1.0 / V; });
  }
  if (contains(fields, "internal_energy")) require_size(file, "internal energy", internal_energy.size(), n);
  for (const auto& [name, values] : extra_fields) {
    if (!contains(fields, name)) continue;
    require_size(file, name, values.size(), n);
    arrays.extra.emplace_back(name, values);
  }

  return {hdf5_image(file, arrays, time, step, index, metadata, fields, appendix, userblock),
          SnapshotRecord{file.filename().string(), time, step, index, n, fields}};
}

template <int D>
SnapshotRecord write_snapshot(
    const fs::path& file, const Particles<D>& particles, std::span<const double> internal_energy,
    double time, long step, int index, const RunMetadata& metadata,
    const std::vector<std::string>& requested,
    const std::vector<std::pair<std::string, std::span<const double>>>& extra_fields) {
  require_parent_directory(file);
  const SnapshotImage image =
      snapshot_image(file, particles, internal_energy, time, step, index, metadata, requested, extra_fields);
  write_file_atomically(file, {image.bytes.data(), image.bytes.size()});
  return image.record;
}


#define LPM_SNAPSHOT_INSTANCES(D)                                                                         \
  template SnapshotImage snapshot_image<D>(const fs::path&, const Particles<D>&, std::span<const double>, \
                                           double, long, int, const RunMetadata&,                         \
                                           const std::vector<std::string>&,                               \
                                           const std::vector<std::pair<std::string, std::span<const double>>>&, \
                                           const SnapshotAppendix*, std::size_t);                         \
  template SnapshotRecord write_snapshot<D>(const fs::path&, const Particles<D>&, std::span<const double>, \
                                            double, long, int, const RunMetadata&,                         \
                                            const std::vector<std::string>&,                               \
                                            const std::vector<std::pair<std::string, std::span<const double>>>&);
LPM_SNAPSHOT_INSTANCES(1)
LPM_SNAPSHOT_INSTANCES(2)
LPM_SNAPSHOT_INSTANCES(3)
#undef LPM_SNAPSHOT_INSTANCES

}  // namespace lpm
