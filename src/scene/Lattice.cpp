#include "scene/Lattice.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace lpm {

namespace {

constexpr std::array<std::string_view, 5> kLatticeNames = {"uniform", "square", "hexagonal", "cubic", "hcp"};

bool odd(long i) { return (i & 1L) != 0; }

// A particle of a run takes 1-7 KiB (docs/performance.md); a lattice candidate is counted at 512
// bytes against the machine's physical memory, so that a lattice refused here could not have run.
constexpr double kBytesPerCandidate = 512.0;
double max_lattice_candidates() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  const double bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 16e9;
  return bytes / kBytesPerCandidate;
}

// Row pitch along each axis and the in-row shift of staggered rows and layers. Row j of a
// hexagonal lattice is shifted by h/2 when j is odd; an hcp B layer (odd l) is the A layer moved
// to the centroid (h/2, pitch_y/3) of one of its triangles, so its points sit at distance h from
// three points of each neighbouring layer.
template <int D>
struct LatticeFrame {
  Vec<D> pitch;
  std::function<Vec<D>(const std::array<long, D>&)> stagger;
};

template <int D>
LatticeFrame<D> frame(LatticeKind kind, double h) {
  if (lattice_dimension(kind) != D) {
    throw std::invalid_argument(fmt::format("lattice '{}' is {}-dimensional, the problem is {}-dimensional",
                                            lattice_name(kind), lattice_dimension(kind), D));
  }
  const auto none = [](const std::array<long, D>&) { return Vec<D>::Zero().eval(); };
  if constexpr (D == 1) {
    return {Vec<1>(h), none};
  } else if constexpr (D == 2) {
    if (kind == LatticeKind::Square) return {Vec<2>(h, h), none};
    return {Vec<2>(h, h * std::sqrt(3.0) / 2.0),
            [h](const std::array<long, 2>& i) { return Vec<2>(odd(i[1]) ? h / 2.0 : 0.0, 0.0); }};
  } else {
    if (kind == LatticeKind::Cubic) return {Vec<3>(h, h, h), none};
    const double dy = h * std::sqrt(3.0) / 2.0;
    return {Vec<3>(h, dy, h * std::sqrt(2.0 / 3.0)), [h, dy](const std::array<long, 3>& i) {
              const bool b_layer = odd(i[2]);
              return Vec<3>((odd(i[1]) ? h / 2.0 : 0.0) + (b_layer ? h / 2.0 : 0.0), b_layer ? dy / 3.0 : 0.0, 0.0);
            }};
  }
}

// Uniform double in [-1, 1) from the top 53 bits of the engine.
double unit_symmetric(std::mt19937_64& engine) { return 2.0 * static_cast<double>(engine() >> 11) * 0x1.0p-53 - 1.0; }

}  // namespace

std::vector<std::string> lattice_kinds() { return {kLatticeNames.begin(), kLatticeNames.end()}; }

std::string_view lattice_name(LatticeKind kind) { return kLatticeNames.at(static_cast<std::size_t>(kind)); }

std::optional<LatticeKind> lattice_kind_from_name(std::string_view name) {
  const auto it = std::find(kLatticeNames.begin(), kLatticeNames.end(), name);
  if (it == kLatticeNames.end()) return std::nullopt;
  return static_cast<LatticeKind>(it - kLatticeNames.begin());
}

int lattice_dimension(LatticeKind kind) {
  switch (kind) {
    case LatticeKind::Uniform: return 1;
    case LatticeKind::Square:
    case LatticeKind::Hexagonal: return 2;
    case LatticeKind::Cubic:
    case LatticeKind::Hcp: return 3;
  }
  throw std::invalid_argument("unknown lattice kind");
}

double cell_volume(LatticeKind kind, double h) {
  switch (kind) {
    case LatticeKind::Uniform: return h;
    case LatticeKind::Square: return h * h;
    case LatticeKind::Hexagonal: return h * h * std::sqrt(3.0) / 2.0;
    case LatticeKind::Cubic: return h * h * h;
    case LatticeKind::Hcp: return h * h * h / std::sqrt(2.0);
  }
  throw std::invalid_argument("unknown lattice kind");
}

template <int D>
std::vector<Vec<D>> lattice_points(LatticeKind kind, double spacing, const Shape<D>& shape,
                                   const Vec<D>& origin_offset) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw std::invalid_argument(fmt::format("lattice spacing must be positive and finite, got {}", spacing));
  }
  const LatticeFrame<D> f = frame<D>(kind, spacing);
  const Box<D> bb = bounding_box(shape);

  // Rows centred in the bounding box, then shifted; the index range covers the box with a margin
  // of two rows for the stagger (at most one pitch) and the rounding of the offset.
  // The candidate rows are counted before any is generated: a spacing far below the shape's size
  // (1e-300, or a light side's equal-mass spacing) would otherwise allocate until memory runs out.
  double candidates = 1.0;
  for (int k = 0; k < D; ++k) candidates *= (bb.hi[k] - bb.lo[k]) / f.pitch[k] + 5.0;
  if (!(candidates <= max_lattice_candidates()))
    throw std::invalid_argument(fmt::format(
        "the lattice at spacing {} would have about {:.3g} candidate points, more than this machine's memory holds "
        "({:.3g}, at {} bytes each): raise particles.spacing",
        spacing, candidates, max_lattice_candidates(), kBytesPerCandidate));
  Vec<D> base;
  std::array<long, D> first{}, last{};
  for (int k = 0; k < D; ++k) {
    const double L = bb.hi[k] - bb.lo[k];
    const double rows = std::max(1.0, std::floor(L / f.pitch[k] + boundary_tolerance));
    base[k] = bb.lo[k] + 0.5 * (L - (rows - 1.0) * f.pitch[k]) + origin_offset[k];
    first[k] = static_cast<long>(std::floor((bb.lo[k] - base[k]) / f.pitch[k])) - 2;
    last[k] = static_cast<long>(std::ceil((bb.hi[k] - base[k]) / f.pitch[k])) + 2;
  }

  const double tol = boundary_tolerance * spacing;
  std::vector<Vec<D>> points;
  std::array<long, D> i = first;
  while (true) {
    Vec<D> x = f.stagger(i);
    for (int k = 0; k < D; ++k) x[k] += base[k] + static_cast<double>(i[k]) * f.pitch[k];
    if (contains(shape, x, tol)) points.push_back(x);
    int k = 0;
    for (; k < D && i[k] == last[k]; ++k) i[k] = first[k];
    if (k == D) break;
    ++i[k];
  }
  return points;
}

template <int D>
void perturb(std::vector<Vec<D>>& points, double spacing, const Perturbation& perturbation) {
  if (!(perturbation.fraction >= 0.0 && perturbation.fraction < 0.5)) {
    throw std::invalid_argument(
        fmt::format("perturbation fraction must be in [0, 0.5), got {}", perturbation.fraction));
  }
  const double radius = perturbation.fraction * spacing;
  std::mt19937_64 engine(perturbation.seed);
  for (Vec<D>& x : points) {
    Vec<D> d;
    do {
      for (int k = 0; k < D; ++k) d[k] = unit_symmetric(engine);
    } while (d.squaredNorm() > 1.0);
    x += radius * d;
  }
}

template <int D>
void fill_particles(Particles<D>& particles, const std::vector<Vec<D>>& points, double cell_volume,
                    const InitialStateFn<D>& initial_state, int material) {
  std::int64_t next_id = particles.id.empty() ? 0 : *std::max_element(particles.id.begin(), particles.id.end()) + 1;
  particles.reserve(particles.size() + points.size());
  for (const Vec<D>& x : points) {
    const InitialState<D> s = initial_state(x);
    if (!(s.density > 0.0) || !std::isfinite(s.density)) {
      throw std::invalid_argument(fmt::format("initial density must be positive and finite, got {} at ({})", s.density,
                                              fmt::join(x.data(), x.data() + D, ", ")));
    }
    particles.push_back(x, s.velocity, 1.0 / s.density, s.pressure, s.density * cell_volume, next_id++, material);
  }
}

#define LPM_INSTANTIATE(D)                                                                                      \
  template std::vector<Vec<D>> lattice_points<D>(LatticeKind, double, const Shape<D>&, const Vec<D>&);          \
  template void perturb<D>(std::vector<Vec<D>>&, double, const Perturbation&);                                 \
  template void fill_particles<D>(Particles<D>&, const std::vector<Vec<D>>&, double, const InitialStateFn<D>&, \
                                  int);
LPM_INSTANTIATE(1)
LPM_INSTANTIATE(2)
LPM_INSTANTIATE(3)
#undef LPM_INSTANTIATE

}  // namespace lpm
