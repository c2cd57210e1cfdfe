#include "io/output/Checkpoint.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_set>

#include "io/output/AtomicFile.hpp"

namespace lpm {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kCheckpointFormat = 1;
constexpr std::size_t kUserBlock = 512;
constexpr std::string_view kMagic = "LPM-CHECKPOINT 1\n";
// What the checkpoint stores per particle: the whole state (Snapshot.hpp adds position, id, mass).
const std::vector<std::string> kStateFields = {"velocity", "pressure", "specific_volume", "material"};

std::uint32_t crc_of(std::span<const char> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {  // zlib takes uInt lengths
    const std::size_t chunk = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + done), static_cast<uInt>(chunk));
    done += chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

[[noreturn]] void refuse(const std::string& name, const std::string& why) {
  throw std::runtime_error(fmt::format("{}: not a usable lpm checkpoint: {}", name, why));
}

// The HDF5 side of parse_checkpoint: every identifier closed on every path.
class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}
  ~Reader() {
    for (auto it = open_.rbegin(); it != open_.rend(); ++it) it->second(it->first);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  hid_t open_image(std::span<const char> bytes) {
    const hid_t fapl = keep(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "a file access list");
    check(H5Pset_fapl_core(fapl, 1 << 20, 0), "selecting the in-memory driver");
    check(H5Pset_file_image(fapl, const_cast<char*>(bytes.data()), bytes.size()), "loading the file image");
    // A name of no file on disk: the core driver refuses one that exists ("file already exists").
    return keep(H5Fopen("lpm checkpoint image", H5F_ACC_RDONLY, fapl), H5Fclose, "the HDF5 file");
  }
  hid_t group(hid_t parent, const char* name) {
    if (H5Lexists(parent, name, H5P_DEFAULT) <= 0) fail(fmt::format("group {} is missing", name));
    return keep(H5Gopen2(parent, name, H5P_DEFAULT), H5Gclose, fmt::format("group {}", name));
  }
  double real(hid_t obj, const char* name) {
    double v = 0.0;
    scalar_attribute(obj, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v);
    if (!std::isfinite(v)) fail(fmt::format("attribute {} is not finite", name));
    return v;
  }
  std::int64_t integer(hid_t obj, const char* name) {
    std::int64_t v = 0;
    scalar_attribute(obj, name, H5T_INTEGER, H5T_NATIVE_INT64, &v);
    return v;
  }
  std::string text_attribute(hid_t obj, const char* name) {
    const hid_t attr = attribute(obj, name, H5T_STRING);
    return read_string(attr, /*dataset=*/false, name);
  }
  std::string text_dataset(hid_t obj, const char* name) {
    if (H5Lexists(obj, name, H5P_DEFAULT) <= 0) fail(fmt::format("dataset {} is missing", name));
    const hid_t set = keep(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose, fmt::format("dataset {}", name));
    require_class(set, true, H5T_STRING, name);
    return read_string(set, /*dataset=*/true, name);
  }
  // A rows x components dataset (rank 1 for one component) of class `cls`, read as `memory`.
  template <class T>
  std::vector<T> array(hid_t obj, const char* name, H5T_class_t cls, hid_t memory, int components,
                       std::optional<std::size_t> rows = std::nullopt) {
    if (H5Lexists(obj, name, H5P_DEFAULT) <= 0) fail(fmt::format("dataset {} is missing", name));
    const hid_t set = keep(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose, fmt::format("dataset {}", name));
    require_class(set, true, cls, name);
    const hid_t space = keep(H5Dget_space(set), H5Sclose, fmt::format("the dataspace of {}", name));
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank != (components == 1 ? 1 : 2)) fail(fmt::format("dataset {} has rank {}", name, rank));
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    if (components > 1 && dims[1] != static_cast<hsize_t>(components))
      fail(fmt::format("dataset {} has {} columns, not {}", name, dims[1], components));
    if (rows && dims[0] != *rows) fail(fmt::format("dataset {} has {} rows, not {}", name, dims[0], *rows));
    if (dims[0] > (std::size_t(1) << 40) / sizeof(T)) fail(fmt::format("dataset {} is too large", name));
    std::vector<T> values(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(components));
    if (!values.empty()) check(H5Dread(set, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), fmt::format("reading {}", name));
    return values;
  }
  // The names and string values of every attribute of `obj`.
  std::vector<std::pair<std::string, std::string>> text_attributes(hid_t obj) {
    H5O_info_t info;
#if H5_VERSION_GE(1, 12, 0)
    check(H5Oget_info3(obj, &info, H5O_INFO_NUM_ATTRS), "counting attributes");
#else
    check(H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS), "counting attributes");
#endif
    std::vector<std::pair<std::string, std::string>> out;
    for (hsize_t k = 0; k < info.num_attrs; ++k) {
      const hid_t attr = keep(H5Aopen_by_idx(obj, ".", H5_INDEX_CRT_ORDER, H5_ITER_NATIVE, k, H5P_DEFAULT, H5P_DEFAULT),
                              H5Aclose, "an attribute");
      const ssize_t length = H5Aget_name(attr, 0, nullptr);
      if (length < 0 || length > 4096) fail("an attribute name is unreadable");
      std::string name(static_cast<std::size_t>(length) + 1, '\0');
      H5Aget_name(attr, name.size(), name.data());
      name.resize(static_cast<std::size_t>(length));
      require_class(attr, false, H5T_STRING, name.c_str());
      out.emplace_back(name, read_string(attr, false, name.c_str()));
    }
    return out;
  }

 private:
  hid_t keep(hid_t id, herr_t (*close)(hid_t), const std::string& what) {
    if (id < 0) {
      const std::string detail = hdf5_detail();
      fail(fmt::format("cannot open {}{}", what, detail.empty() ? "" : " (" + detail + ")"));
    }
    open_.emplace_back(id, close);
    return id;
  }
  void check(herr_t status, const std::string& what) {
    if (status < 0) fail(fmt::format("{} failed", what));
  }
  // HDF5's innermost error description, for the message.
  static std::string hdf5_detail() {
    std::string detail;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
          if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
          return 0;
        },
        &detail);
    return detail;
  }
  hid_t attribute(hid_t obj, const char* name, H5T_class_t cls) {
    if (H5Aexists(obj, name) <= 0) fail(fmt::format("attribute {} is missing", name));
    const hid_t attr = keep(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, fmt::format("attribute {}", name));
    require_class(attr, false, cls, name);
    return attr;
  }
  void scalar_attribute(hid_t obj, const char* name, H5T_class_t cls, hid_t memory, void* value) {
    const hid_t attr = attribute(obj, name, cls);
    const hid_t space = keep(H5Aget_space(attr), H5Sclose, fmt::format("the dataspace of {}", name));
    if (H5Sget_simple_extent_type(space) != H5S_SCALAR) fail(fmt::format("attribute {} is not a scalar", name));
    check(H5Aread(attr, memory, value), fmt::format("reading attribute {}", name));
  }
  void require_class(hid_t obj, bool dataset, H5T_class_t cls, const char* name) {
    const hid_t type = keep(dataset ? H5Dget_type(obj) : H5Aget_type(obj), H5Tclose, fmt::format("the type of {}", name));
    if (H5Tget_class(type) != cls) fail(fmt::format("{} has the wrong type", name));
    if (cls == H5T_STRING && H5Tis_variable_str(type) <= 0) fail(fmt::format("{} is not a variable-length string", name));
    if (cls != H5T_STRING && H5Tget_size(type) != 8 && !(cls == H5T_INTEGER && H5Tget_size(type) == 4))
      fail(fmt::format("{} has a {}-byte type", name, H5Tget_size(type)));
  }
  // A scalar variable-length UTF-8 string.
  std::string read_string(hid_t obj, bool dataset, const char* name) {
    const hid_t space = keep(dataset ? H5Dget_space(obj) : H5Aget_space(obj), H5Sclose, fmt::format("the dataspace of {}", name));
    if (H5Sget_simple_extent_type(space) != H5S_SCALAR) fail(fmt::format("{} is not a scalar string", name));
    const hid_t type = keep(H5Tcopy(H5T_C_S1), H5Tclose, "a string type");
    check(H5Tset_size(type, H5T_VARIABLE), "a string type");
    check(H5Tset_cset(type, H5T_CSET_UTF8), "a string type");
    char* text = nullptr;
    check(dataset ? H5Dread(obj, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) : H5Aread(obj, type, &text),
          fmt::format("reading {}", name));
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  [[noreturn]] void fail(const std::string& why) {
    H5Eclear2(H5E_DEFAULT);
    refuse(name_, why);
  }

  std::string name_;
  std::vector<std::pair<hid_t, herr_t (*)(hid_t)>> open_;
};

// The user block's text: magic, the file's size and the CRC-32 of the bytes after the block.
std::string header_text(std::size_t size, std::uint32_t crc) {
  return fmt::format("{}size {}\ncrc32 {:08x}\n", kMagic, size, crc);
}

void check_header(const std::string& name, std::span<const char> bytes) {
  if (bytes.size() < kUserBlock || std::string_view(bytes.data(), kMagic.size()) != kMagic)
    refuse(name, "it does not start with the checkpoint header (written by lpm run)");
  std::size_t size = 0;
  unsigned crc = 0;
  const std::string block(bytes.data(), kUserBlock);
  if (std::sscanf(block.c_str() + kMagic.size(), "size %zu\ncrc32 %8x\n", &size, &crc) != 2)
    refuse(name, "its header is damaged");
  if (size != bytes.size())
    refuse(name, fmt::format("it has {} bytes, its header says {} (a truncated or extended file)", bytes.size(), size));
  if (crc_of(bytes.subspan(kUserBlock)) != crc) refuse(name, "its checksum does not match (the file is damaged)");
}

std::size_t physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page)
                               : std::numeric_limits<std::size_t>::max();
}

}  // namespace

// HDF5's image starts at the superblock, after the user block it reserved: the block goes before it.
std::vector<char> seal_checkpoint(std::span<const char> hdf5_image) {
  std::vector<char> bytes(kUserBlock + hdf5_image.size(), '\0');
  std::copy(hdf5_image.begin(), hdf5_image.end(), bytes.begin() + kUserBlock);
  const std::string header = header_text(bytes.size(), crc_of({bytes.data() + kUserBlock, bytes.size() - kUserBlock}));
  std::memcpy(bytes.data(), header.data(), header.size());
  return bytes;
}

template <int D>
void write_checkpoint(const fs::path& file, const Particles<D>& particles, const CheckpointState& state,
                      const RunMetadata& metadata) {
  SnapshotAppendix a;
  a.group = "checkpoint";
  a.doubles = {{"time", state.time},   {"dt", state.dt}, {"mass0", state.mass0}, {"energy0", state.energy0},
               {"momentum_scale0", state.momentum_scale0}};
  a.integers = {{"step", state.step},
                {"rhs_evaluations", state.rhs_evaluations},
                {"rejected_steps", state.rejected_steps},
                {"format_version", kCheckpointFormat}};
  std::string fields;
  if (!state.snapshots.empty()) fields = fmt::format("{}", fmt::join(state.snapshots.front().fields, ","));
  a.strings = {{"integrator", state.integrator}, {"snapshot_fields", fields}};
  std::vector<double> times;
  std::vector<std::int64_t> steps, counts;
  for (const SnapshotRecord& r : state.snapshots) {
    times.push_back(r.time);
    steps.push_back(r.step);
    counts.push_back(static_cast<std::int64_t>(r.particle_count));
  }
  a.double_arrays = {{"momentum0", {state.momentum0.begin(), state.momentum0.end()}},
                     {"surface_center", {state.surface_center.begin(), state.surface_center.end()}},
                     {"snapshot_times", times},
                     {"ode_state", state.ode_state},
                     {"history", state.history}};
  a.integer_arrays = {{"snapshot_steps", steps}, {"snapshot_particles", counts}};
  require_parent_directory(file);
  const SnapshotImage image = snapshot_image<D>(file, particles, {}, state.time, state.step,
                                                static_cast<int>(state.snapshots.size()), metadata, kStateFields, {}, &a,
                                                kUserBlock);
  const std::vector<char> bytes = seal_checkpoint(image.bytes);
  write_file_atomically(file, {bytes.data(), bytes.size()});
}

template <int D>
Checkpoint<D> parse_checkpoint(const std::string& name, std::span<const char> bytes) {
  check_header(name, bytes);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Reader r(name);
  const hid_t root = r.open_image(bytes);
  if (const auto dim = r.integer(root, "dimension"); dim != D)
    refuse(name, fmt::format("it holds a {}D state, the problem is {}D", dim, D));
  const hid_t g = r.group(root, "checkpoint");
  if (const auto v = r.integer(g, "format_version"); v != kCheckpointFormat)
    refuse(name, fmt::format("format version {} (this lpm reads {})", v, kCheckpointFormat));
  Checkpoint<D> c;
  CheckpointState& s = c.state;
  s.time = r.real(g, "time");
  s.dt = r.real(g, "dt");
  s.step = static_cast<long>(r.integer(g, "step"));
  s.rhs_evaluations = r.integer(g, "rhs_evaluations");
  s.rejected_steps = r.integer(g, "rejected_steps");
  s.mass0 = r.real(g, "mass0");
  s.energy0 = r.real(g, "energy0");
  s.momentum_scale0 = r.real(g, "momentum_scale0");
  s.integrator = r.text_attribute(g, "integrator");
  if (s.time < 0 || s.dt < 0 || s.step < 0 || s.rhs_evaluations < 0 || s.rejected_steps < 0)
    refuse(name, "a negative time, step or count");
  const auto momentum0 = r.array<double>(g, "momentum0", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1, 3);
  std::copy(momentum0.begin(), momentum0.end(), s.momentum0.begin());
  const auto center = r.array<double>(g, "surface_center", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1, 3);
  std::copy(center.begin(), center.end(), s.surface_center.begin());
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(s.momentum0[k]) || !std::isfinite(s.surface_center[k])) refuse(name, "a non-finite total or centre");
  s.ode_state = r.array<double>(g, "ode_state", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1);
  s.history = r.array<double>(g, "history", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1);
  const auto times = r.array<double>(g, "snapshot_times", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1);
  const auto steps = r.array<std::int64_t>(g, "snapshot_steps", H5T_INTEGER, H5T_NATIVE_INT64, 1, times.size());
  const auto counts = r.array<std::int64_t>(g, "snapshot_particles", H5T_INTEGER, H5T_NATIVE_INT64, 1, times.size());
  std::vector<std::string> fields;
  {
    const std::string list = r.text_attribute(g, "snapshot_fields");
    for (std::size_t at = 0; at < list.size();) {
      const std::size_t comma = std::min(list.find(',', at), list.size());
      fields.push_back(list.substr(at, comma - at));
      at = comma + 1;
    }
  }
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k]) || times[k] > s.time || (k > 0 && times[k] < times[k - 1]) || steps[k] < 0 ||
        steps[k] > s.step || counts[k] < 0)
      refuse(name, fmt::format("snapshot {} of its series is out of order", k));
    s.snapshots.push_back({snapshot_file_name(static_cast<int>(k)), times[k], static_cast<long>(steps[k]),
                           static_cast<int>(k), static_cast<std::size_t>(counts[k]), fields});
  }

  const hid_t run = r.group(root, "run");
  c.problem_text = r.text_dataset(run, "problem_text");
  c.scheme_parameters = r.text_attributes(r.group(run, "scheme_parameters"));

  const hid_t pg = r.group(root, "particles");
  const auto position = r.array<double>(pg, "position", H5T_FLOAT, H5T_NATIVE_DOUBLE, 3);
  const std::size_t n = position.size() / 3;
  const auto velocity = r.array<double>(pg, "velocity", H5T_FLOAT, H5T_NATIVE_DOUBLE, 3, n);
  const auto P = r.array<double>(pg, "pressure", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1, n);
  const auto V = r.array<double>(pg, "specific_volume", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1, n);
  const auto m = r.array<double>(pg, "mass", H5T_FLOAT, H5T_NATIVE_DOUBLE, 1, n);
  const auto id = r.array<std::int64_t>(pg, "id", H5T_INTEGER, H5T_NATIVE_INT64, 1, n);
  const auto material = r.array<std::int32_t>(pg, "material", H5T_INTEGER, H5T_NATIVE_INT32, 1, n);
  if (n == 0) refuse(name, "it holds no particles");
  Particles<D>& p = c.particles;
  p.resize(n);
  std::unordered_set<std::int64_t> ids;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) p.x[i][k] = position[3 * i + k], p.u[i][k] = velocity[3 * i + k];
    p.P[i] = P[i], p.V[i] = V[i], p.m[i] = m[i], p.id[i] = id[i], p.material[i] = material[i];
    bool finite = std::isfinite(P[i]) && std::isfinite(V[i]) && V[i] > 0 && std::isfinite(m[i]) && m[i] > 0;
    for (int k = 0; k < D; ++k) finite = finite && std::isfinite(p.x[i][k]) && std::isfinite(p.u[i][k]);
    if (!finite) refuse(name, fmt::format("particle {} has a non-finite or non-positive value", i));
    if (material[i] < 0) refuse(name, fmt::format("particle {} has material {}", i, material[i]));
    if (!ids.insert(id[i]).second) refuse(name, fmt::format("particle id {} repeats", id[i]));
  }
  return c;
}

template <int D>
Checkpoint<D> read_checkpoint(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) refuse(file.string(), "not a regular file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) refuse(file.string(), ec.message());
  if (size > physical_memory()) refuse(file.string(), fmt::format("{} bytes, more than this machine's memory", size));
  std::vector<char> bytes(static_cast<std::size_t>(size));
  std::ifstream in(file, std::ios::binary);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())) || in.peek() != std::char_traits<char>::eof())
    refuse(file.string(), "it cannot be read whole");
  return parse_checkpoint<D>(file.string(), bytes);
}

#define LPM_CHECKPOINT_INSTANCES(D)                                                                     \
  template void write_checkpoint<D>(const fs::path&, const Particles<D>&, const CheckpointState&,      \
                                    const RunMetadata&);                                                \
  template Checkpoint<D> parse_checkpoint<D>(const std::string&, std::span<const char>);                \
  template Checkpoint<D> read_checkpoint<D>(const fs::path&);
LPM_CHECKPOINT_INSTANCES(1)
LPM_CHECKPOINT_INSTANCES(2)
LPM_CHECKPOINT_INSTANCES(3)
#undef LPM_CHECKPOINT_INSTANCES

}  // namespace lpm
