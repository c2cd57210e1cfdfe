#include <Eigen/Core>
#include <CLI/Version.hpp>
#include <fmt/format.h>
#include <nanoflann.hpp>
#include <sundials/sundials_config.h>
#include <toml++/toml.h>

#include "GitRevision.hpp"
#include "app/Run.hpp"
#include "io/output/Snapshot.hpp"

namespace lpm {

std::string code_version() { return LPM_VERSION; }
std::string git_revision() { return LPM_GIT_REVISION; }

std::vector<std::pair<std::string, std::string>> library_versions() {
  return {
      {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"hdf5", hdf5_version()},
      {"sundials", SUNDIALS_VERSION},
      {"tomlplusplus", fmt::format("{}.{}.{}", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH)},
      {"cli11", CLI11_VERSION},
      {"nanoflann", fmt::format("{}.{}.{}", NANOFLANN_VERSION >> 8, (NANOFLANN_VERSION >> 4) & 0xf, NANOFLANN_VERSION & 0xf)},
      {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
#ifdef LPM_KLU_VERSION
      {"suitesparse_klu", LPM_KLU_VERSION},
#endif
  };
}

}  // namespace lpm
