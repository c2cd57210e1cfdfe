#pragma once
// Small fixed-size vectors for positions and velocities. Dimension is a template parameter
// from here down, chosen once at start-up; inner loops never branch on it.
#include <Eigen/Core>
#include <cstdint>

namespace lpm {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

using Index = std::int32_t;

}  // namespace lpm
