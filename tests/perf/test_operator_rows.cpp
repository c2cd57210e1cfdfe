// Operator sets built with axis_rows_only hold exactly the d/dx_a and d2/dx_a^2 rows of the
// full sets (same stencils, same orders), and a threaded build equals the serial one.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "neighbors/NeighborSearch.hpp"
#include "wls/Operators.hpp"

using namespace lpm;

namespace {

// A jittered 3D lattice, so stencils are irregular and some fits lower their order.
std::vector<Vec<3>> jittered(int per_axis) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<Vec<3>> x;
  const double h = 1.0 / per_axis;
  for (int k = 0; k < per_axis; ++k)
    for (int j = 0; j < per_axis; ++j)
      for (int i = 0; i < per_axis; ++i)
        x.push_back(Vec<3>{(i + 0.5 + jitter(rng)) * h, (j + 0.5 + jitter(rng)) * h, (k + 0.5 + jitter(rng)) * h});
  return x;
}

}  // namespace

TEST_CASE("axis_rows_only keeps the axis rows of the full operator sets", "[wls][threads]") {
  Box<3> box;
  box.lo.setZero();
  box.hi.setOnes();
  box.periodic.fill(true);
  const auto x = jittered(14);
  const std::span<const Vec<3>> pos(x);
  const NeighborList nl = find_neighbors<3>(pos, box, 3.1 / 14);
  const std::vector<Stencil> stencils = one_sided_stencils(3);
  WlsOptions o;
  o.order = 2;
  o.weight = WeightKind::uniform;
  const auto full = build_operator_sets<3>(pos, nl, box, o, stencils);
  o.axis_rows_only = true;
  std::vector<WlsOperators<3>> axis;
  OperatorBuildScratch<3> scratch;
  build_operator_sets<3>(pos, nl, box, o, stencils, axis, scratch);
  REQUIRE(axis.size() == full.size());
  double worst = 0.0;
  for (std::size_t s = 0; s < full.size(); ++s) {
    const int a = stencils[s].axis;
    CHECK(axis[s].n_rows == 2);
    CHECK(axis[s].neighbors == full[s].neighbors);
    CHECK(axis[s].order_used == full[s].order_used);
    for (std::size_t i = 0; i < full[s].size(); ++i)
      for (const Derivative d : {first_derivative(a), second_derivative(a, a)}) {
        const auto wf = full[s].weights_of(i, row_of<3>(d));
        const auto wa = axis[s].weights_of(i, axis[s].row[static_cast<int>(d)]);
        for (std::size_t k = 0; k < wf.size(); ++k) worst = std::max(worst, std::abs(wf[k] - wa[k]) / (std::abs(wf[k]) + 1.0));
      }
  }
  // Same QR, same solves; only the batched application of Q may round differently.
  CHECK(worst < 1e-13);
  const auto hist = count_orders<3>(axis[0]);
  CHECK(hist[2] > 0);

#ifdef _OPENMP
  omp_set_num_threads(1);
  std::vector<WlsOperators<3>> serial;
  OperatorBuildScratch<3> serial_scratch;
  build_operator_sets<3>(pos, nl, box, o, stencils, serial, serial_scratch);
  omp_set_num_threads(2);
  std::vector<WlsOperators<3>> threaded;
  build_operator_sets<3>(pos, nl, box, o, stencils, threaded, scratch);
  build_operator_sets<3>(pos, nl, box, o, stencils, threaded, scratch);  // storage reused
  omp_set_num_threads(1);
  for (std::size_t s = 0; s < serial.size(); ++s) {
    CHECK(threaded[s].offsets == serial[s].offsets);
    CHECK(threaded[s].neighbors == serial[s].neighbors);
    CHECK(threaded[s].weights == serial[s].weights);
    CHECK(threaded[s].order_used == serial[s].order_used);
    CHECK(threaded[s].coincident_ignored == serial[s].coincident_ignored);
    CHECK(threaded[s].row == serial[s].row);
  }
#endif
}
