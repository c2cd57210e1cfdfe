// Writes DIR/{1d,2d,3d}/ with two snapshots each, snapshots.xmf, and (1D) reference.csv, for
// the Python script checks. The pressure is a Gaussian pulse 1 + exp(-|x - c|^2 / w^2) on a
// uniform lattice of the unit cube, so the readers can check values against the formula.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/output/Snapshot.hpp"
#include "io/output/Xdmf.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kWidth = 0.1;

template <int D>
double pulse(const lpm::Vec<D>& x) {
  return 1.0 + std::exp(-(x.array() - 0.5).square().sum() / (kWidth * kWidth));
}

template <int D>
void write_series(const fs::path& dir, int per_side) {
  fs::create_directories(dir);
  const double h = 1.0 / per_side;
  lpm::Particles<D> p;
  int count = 1;
  for (int d = 0; d < D; ++d) count *= per_side;
  for (int k = 0; k < count; ++k) {
    lpm::Vec<D> x;
    int rest = k;
    for (int d = 0; d < D; ++d) {
      x[d] = (rest % per_side + 0.5) * h;
      rest /= per_side;
    }
    const double P = pulse<D>(x);
    p.push_back(x, lpm::Vec<D>::Constant(0.1 * (P - 1.0)), 1.0 / P, P, std::pow(h, D), k,
                x[0] < 0.5 ? 0 : 1);
  }
  std::vector<double> e(p.size()), order(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    e[i] = 2.5 * p.P[i] * p.V[i];  // polytropic, gamma = 1.4
    order[i] = p.material[i] == 0 ? 1.0 : 2.0;
  }
  lpm::RunMetadata meta;
  meta.problem_text = "# sample\n[problem]\ndimension = " + std::to_string(D) + "\n";
  meta.problem_path = "sample.toml";
  meta.code_version = "sample";
  meta.git_revision = "none";
  meta.library_versions = {{"hdf5", lpm::hdf5_version()}};
  meta.scheme_parameters = {{"cfl", "0.5"}};

  lpm::XdmfSeries series(dir);
  for (int index = 0; index < 2; ++index) {
    series.add(lpm::write_snapshot<D>(
        dir / lpm::snapshot_file_name(index), p, e, 0.5 * index, 10 * index, index, meta,
        {"velocity", "pressure", "density", "specific_volume", "internal_energy", "material",
         "order_used"},
        {{"order_used", order}}));
  }
  if (D == 1) {
    std::ofstream csv(dir / "reference.csv");
    csv << "x,pressure\n";
    for (int k = 0; k <= 400; ++k) {
      const double x = k / 400.0;
      csv << x << ',' << 1.0 + std::exp(-(x - 0.5) * (x - 0.5) / (kWidth * kWidth)) << '\n';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  try {
    const fs::path root = argv[1];
    write_series<1>(root / "1d", 101);
    write_series<2>(root / "2d", 30);
    write_series<3>(root / "3d", 12);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_sample_snapshots: %s\n", e.what());
    return 1;
  }
  return 0;
}
