#include <catch2/catch.hpp>
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "TempDir.hpp"
#include "io/output/Snapshot.hpp"

namespace fs = std::filesystem;
using lpm::Particles;
using lpm::RunMetadata;

namespace {

// Readers on the HDF5 C API, independent of the writer's code. Each REQUIREs success.
class H5File {
 public:
  explicit H5File(const fs::path& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    REQUIRE(id_ >= 0);
  }
  ~H5File() { H5Fclose(id_); }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  bool exists(const char* path) const { return H5Lexists(id_, path, H5P_DEFAULT) > 0; }

  template <class T>
  std::vector<T> read(const std::string& path, std::vector<hsize_t>& dims) const {
    const hid_t set = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    REQUIRE(set >= 0);
    const hid_t space = H5Dget_space(set);
    const int rank = H5Sget_simple_extent_ndims(space);
    dims.assign(static_cast<std::size_t>(rank), 0);
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::size_t count = 1;
    for (const hsize_t d : dims) count *= d;
    std::vector<T> values(count);
    if (count > 0) REQUIRE(H5Dread(set, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
    H5Sclose(space);
    H5Dclose(set);
    return values;
  }

  template <class T>
  T attribute(const char* object, const char* name) const {
    const hid_t attr = H5Aopen_by_name(id_, object, name, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(attr >= 0);
    T value{};
    if constexpr (std::is_same_v<T, std::string>) {
      value = read_string([&](hid_t type, void* buf) { return H5Aread(attr, type, buf); });
    } else {
      REQUIRE(H5Aread(attr, memory_type<T>(), &value) >= 0);
    }
    H5Aclose(attr);
    return value;
  }

  std::string string_dataset(const char* path) const {
    const hid_t set = H5Dopen2(id_, path, H5P_DEFAULT);
    REQUIRE(set >= 0);
    const std::string value = read_string([&](hid_t type, void* buf) {
      return H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    });
    H5Dclose(set);
    return value;
  }

  int attribute_count(const char* object) const {
    H5O_info_t info;
    REQUIRE(H5Oget_info_by_name(id_, object, &info, H5P_DEFAULT) >= 0);
    return static_cast<int>(info.num_attrs);
  }

 private:
  template <class T>
  static hid_t memory_type() {
    if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
    if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
    if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  }

  template <class Read>
  static std::string read_string(Read read) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    char* text = nullptr;
    REQUIRE(read(type, &text) >= 0);
    std::string value(text);
    H5free_memory(text);
    H5Tclose(type);
    return value;
  }

  hid_t id_;
};

template <int D>
Particles<D> sample_particles(std::size_t n) {
  Particles<D> p;
  for (std::size_t i = 0; i < n; ++i) {
    lpm::Vec<D> x, u;
    for (int d = 0; d < D; ++d) {
      x[d] = static_cast<double>(i) + 0.1 * (d + 1);
      u[d] = -0.5 * x[d];
    }
    p.push_back(x, u, 1.0 + 0.5 * static_cast<double>(i), 2.0 + static_cast<double>(i),
                0.25 * static_cast<double>(i + 1), 100 + 7 * static_cast<std::int64_t>(i),
                static_cast<std::int32_t>(i % 2));
  }
  return p;
}

RunMetadata sample_metadata() {
  RunMetadata m;
  m.problem_text = "[problem]\nname = \"sod \\\"tube\\\"\"\n# caf\xc3\xa9\n";
  m.problem_path = "problems/sod.toml";
  m.code_version = "0.1.0";
  m.git_revision = "abc123def456-dirty";
  m.library_versions = {{"hdf5", lpm::hdf5_version()}, {"eigen", "3.4.0"}};
  m.scheme_parameters = {{"cfl", "0.5"}, {"order", "2"}};
  return m;
}

// The message of the `Exception` that f() throws; fails the test if it returns normally
// (an exception of another type propagates and fails it too).
template <class Exception, class F>
std::string thrown_message(F f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  FAIL("no exception thrown");
  return {};
}

using Dim1 = std::integral_constant<int, 1>;
using Dim2 = std::integral_constant<int, 2>;
using Dim3 = std::integral_constant<int, 3>;

const std::vector<std::string> kAllBuiltIn = {"velocity", "pressure", "density",
                                              "specific_volume", "internal_energy", "material"};

}  // namespace

TEMPLATE_TEST_CASE("snapshot round trip keeps values, shapes and metadata", "[output][snapshot]",
                   Dim1, Dim2, Dim3) {
  constexpr int D = TestType::value;
  lpm::test::TempDir dir;
  const std::size_t n = 5;
  const Particles<D> p = sample_particles<D>(n);
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i) e[i] = 3.5 * static_cast<double>(i);
  const fs::path file = dir.path() / lpm::snapshot_file_name(7);

  const lpm::SnapshotRecord record =
      lpm::write_snapshot<D>(file, p, e, 0.125, 42, 7, sample_metadata(), kAllBuiltIn);

  CHECK(dir.entries() == std::vector<std::string>{"snapshot_00007.h5"});
  CHECK(record.file_name == "snapshot_00007.h5");
  CHECK(record.time == 0.125);
  CHECK(record.step == 42);
  CHECK(record.index == 7);
  CHECK(record.particle_count == n);
  CHECK(record.fields == std::vector<std::string>{"id", "mass", "velocity", "pressure", "density",
                                                  "specific_volume", "internal_energy", "material"});

  const H5File h5(file);
  CHECK(h5.attribute<double>("/", "time") == 0.125);
  CHECK(h5.attribute<std::int64_t>("/", "step") == 42);
  CHECK(h5.attribute<std::int32_t>("/", "dimension") == D);
  CHECK(h5.attribute<std::int32_t>("/", "snapshot_index") == 7);
  CHECK(h5.attribute<std::int32_t>("/", "format_version") == 1);

  // Binary floating point round-trips exactly: every check below is an equality.
  std::vector<hsize_t> dims;
  const auto x = h5.read<double>("/particles/position", dims);
  CHECK(dims == std::vector<hsize_t>{n, 3});
  const auto u = h5.read<double>("/particles/velocity", dims);
  CHECK(dims == std::vector<hsize_t>{n, 3});
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      CHECK(x[3 * i + d] == (d < D ? p.x[i][d] : 0.0));
      CHECK(u[3 * i + d] == (d < D ? p.u[i][d] : 0.0));
    }
  }
  const auto P = h5.read<double>("/particles/pressure", dims);
  CHECK(dims == std::vector<hsize_t>{n});
  CHECK(P == p.P);
  CHECK(h5.read<double>("/particles/specific_volume", dims) == p.V);
  CHECK(h5.read<double>("/particles/mass", dims) == p.m);
  CHECK(h5.read<double>("/particles/internal_energy", dims) == e);
  const auto rho = h5.read<double>("/particles/density", dims);
  for (std::size_t i = 0; i < n; ++i) CHECK(rho[i] == 1.0 / p.V[i]);
  CHECK(h5.read<std::int64_t>("/particles/id", dims) == p.id);
  CHECK(dims == std::vector<hsize_t>{n});
  CHECK(h5.read<std::int32_t>("/particles/material", dims) == p.material);

  const RunMetadata m = sample_metadata();
  CHECK(h5.string_dataset("/run/problem_text") == m.problem_text);
  CHECK(h5.attribute<std::string>("/run", "problem_path") == m.problem_path);
  CHECK(h5.attribute<std::string>("/run", "code_version") == m.code_version);
  CHECK(h5.attribute<std::string>("/run", "git_revision") == m.git_revision);
  CHECK(h5.attribute_count("/run/library_versions") == 2);
  CHECK(h5.attribute<std::string>("/run/library_versions", "hdf5") == lpm::hdf5_version());
  CHECK(h5.attribute<std::string>("/run/library_versions", "eigen") == "3.4.0");
  CHECK(h5.attribute_count("/run/scheme_parameters") == 2);
  CHECK(h5.attribute<std::string>("/run/scheme_parameters", "cfl") == "0.5");
  CHECK(h5.attribute<std::string>("/run/scheme_parameters", "order") == "2");
}

TEST_CASE("snapshot writes only the requested fields", "[output][snapshot]") {
  lpm::test::TempDir dir;
  const std::size_t n = 4;
  const Particles<2> p = sample_particles<2>(n);
  const std::vector<double> order_used = {1, 2, 2, 1};
  const std::vector<double> limiter_phi = {0.0, 0.5, 1.0, 0.25};
  const fs::path file = dir.path() / "snapshot_00000.h5";

  // The internal energy may be empty when it is not requested; "mass" listed again is harmless.
  const auto record = lpm::write_snapshot<2>(
      file, p, {}, 0.0, 0, 0, RunMetadata{}, {"pressure", "order_used", "mass"},
      {{"order_used", order_used}, {"limiter_phi", limiter_phi}});
  CHECK(record.fields == std::vector<std::string>{"id", "mass", "pressure", "order_used"});

  const H5File h5(file);
  for (const char* present : {"/particles/position", "/particles/id", "/particles/mass",
                              "/particles/pressure", "/particles/order_used"}) {
    CAPTURE(present);
    CHECK(h5.exists(present));
  }
  for (const char* absent : {"/particles/velocity", "/particles/density",
                             "/particles/specific_volume", "/particles/internal_energy",
                             "/particles/material", "/particles/limiter_phi"}) {
    CAPTURE(absent);
    CHECK_FALSE(h5.exists(absent));
  }
  std::vector<hsize_t> dims;
  CHECK(h5.read<double>("/particles/order_used", dims) == order_used);
  CHECK(h5.string_dataset("/run/problem_text").empty());
  CHECK(h5.attribute_count("/run/library_versions") == 0);
}

TEST_CASE("snapshot of no particles has empty datasets", "[output][snapshot]") {
  lpm::test::TempDir dir;
  const fs::path file = dir.path() / "snapshot_00000.h5";
  lpm::write_snapshot<3>(file, Particles<3>{}, {}, 1.0, 3, 0, RunMetadata{}, kAllBuiltIn);
  const H5File h5(file);
  std::vector<hsize_t> dims;
  CHECK(h5.read<double>("/particles/position", dims).empty());
  CHECK(dims == std::vector<hsize_t>{0, 3});
  CHECK(h5.read<std::int32_t>("/particles/material", dims).empty());
  CHECK(dims == std::vector<hsize_t>{0});
}

TEST_CASE("snapshot argument errors leave nothing on disk", "[output][snapshot]") {
  lpm::test::TempDir dir;
  const Particles<1> p = sample_particles<1>(3);
  const std::vector<double> e = {1.0, 2.0, 3.0};
  const std::vector<double> short_field = {1.0, 2.0};
  const fs::path file = dir.path() / "snapshot_00001.h5";

  CHECK_THAT(thrown_message<std::invalid_argument>(
                 [&] { lpm::write_snapshot<1>(file, p, e, 0.0, 0, 1, {}, {"presure"}); }),
             Catch::Contains("unknown field 'presure'") && Catch::Contains("specific_volume"));
  CHECK_THROWS_WITH(lpm::write_snapshot<1>(file, p, short_field, 0.0, 0, 1, {}, {"internal_energy"}),
                    Catch::Contains("internal energy has 2 values for 3 particles"));
  CHECK_THROWS_WITH(lpm::write_snapshot<1>(file, p, e, 0.0, 0, 1, {}, {"phi"}, {{"phi", short_field}}),
                    Catch::Contains("phi has 2 values"));
  CHECK_THROWS_WITH(lpm::write_snapshot<1>(file, p, e, 0.0, 0, 1, {}, {"pressure"}, {{"pressure", e}}),
                    Catch::Contains("name of a built-in field"));
  CHECK_THROWS_WITH(lpm::write_snapshot<1>(file, p, e, 0.0, 0, 1, {}, {"a/b"}, {{"a/b", e}}),
                    Catch::Contains("invalid field name"));
  CHECK_THROWS_AS(lpm::snapshot_file_name(-1), std::invalid_argument);
  CHECK(dir.entries().empty());
}

TEST_CASE("snapshot into a missing directory throws a clear error", "[output][snapshot]") {
  lpm::test::TempDir dir;
  const fs::path missing = dir.path() / "not_there";
  const fs::path file = missing / "snapshot_00000.h5";
  CHECK_THAT(thrown_message<std::runtime_error>([&] {
               lpm::write_snapshot<1>(file, sample_particles<1>(2), {}, 0.0, 0, 0, {}, {});
             }),
             Catch::Contains("snapshot_00000.h5") && Catch::Contains("not_there") &&
                 Catch::Contains("does not exist"));
  CHECK_FALSE(fs::exists(missing));
  CHECK(dir.entries().empty());
}

TEST_CASE("a failed HDF5 write removes its temporary and keeps the old snapshot",
          "[output][snapshot]") {
  lpm::test::TempDir dir;
  const Particles<2> p = sample_particles<2>(3);
  const fs::path file = dir.path() / "snapshot_00002.h5";
  lpm::write_snapshot<2>(file, p, {}, 0.5, 10, 2, sample_metadata(), {"pressure"});

  // Two attributes with one name make H5Acreate fail half way through the file.
  RunMetadata bad = sample_metadata();
  bad.library_versions.push_back({"hdf5", "again"});
  CHECK_THAT(thrown_message<std::runtime_error>(
                 [&] { lpm::write_snapshot<2>(file, p, {}, 0.75, 11, 2, bad, {"pressure"}); }),
             Catch::Contains("snapshot_00002.h5") && Catch::Contains("creating attribute hdf5"));
  CHECK(dir.entries() == std::vector<std::string>{"snapshot_00002.h5"});
  CHECK(H5File(file).attribute<double>("/", "time") == 0.5);

  // Overwriting with a good write replaces the file.
  lpm::write_snapshot<2>(file, p, {}, 0.75, 11, 2, sample_metadata(), {"pressure"});
  CHECK(dir.entries() == std::vector<std::string>{"snapshot_00002.h5"});
  CHECK(H5File(file).attribute<double>("/", "time") == 0.75);
}

TEST_CASE("snapshot file names are zero padded", "[output][snapshot]") {
  CHECK(lpm::snapshot_file_name(0) == "snapshot_00000.h5");
  CHECK(lpm::snapshot_file_name(123) == "snapshot_00123.h5");
  CHECK(lpm::snapshot_file_name(123456) == "snapshot_123456.h5");
}
