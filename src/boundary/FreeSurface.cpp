#include "boundary/FreeSurface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "neighbors/NeighborSearch.hpp"
#include "wls/Fit.hpp"

namespace lpm {

namespace {

constexpr double pi = 3.14159265358979323846;

std::vector<Vec<2>> make_directions_2d() {
  std::vector<Vec<2>> d;
  for (int k = 0; k < 12; ++k) d.emplace_back(std::cos(k * pi / 6), std::sin(k * pi / 6));
  return d;
}

// Icosahedron vertices (0, +-1, +-phi) cyclically, and its face centres, the dodecahedron's
// vertices (+-1, +-1, +-1) and (0, +-1/phi, +-phi) cyclically.
std::vector<Vec<3>> make_directions_3d() {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Vec<3>> d;
  auto cyclic = [&](double a, double b) {
    for (double sa : {-1.0, 1.0})
      for (double sb : {-1.0, 1.0}) {
        d.emplace_back(0.0, sa * a, sb * b);
        d.emplace_back(sa * a, sb * b, 0.0);
        d.emplace_back(sb * b, 0.0, sa * a);
      }
  };
  cyclic(1.0, phi);
  cyclic(1.0 / phi, phi);
  for (double x : {-1.0, 1.0})
    for (double y : {-1.0, 1.0})
      for (double z : {-1.0, 1.0}) d.emplace_back(x, y, z);
  for (auto& v : d) v.normalize();
  return d;
}

using Mask = std::uint32_t;  // one bit per direction (at most 32)

template <int D>
double cone_cos(const SurfaceGhostOptions& o) {
  const double deg = o.cone_half_angle_deg > 0 ? o.cone_half_angle_deg : (D == 2 ? 45.0 : 50.0);
  return std::cos(deg * pi / 180.0);
}

template <int D>
Mask all_cones() {
  return surface_directions<D>().size() == 32 ? ~Mask{0} : (Mask{1} << surface_directions<D>().size()) - 1;
}

// Bits of the cones around x that hold one of `neighbors` (indices into `points`, sorted by
// distance) within `radius`; stops once every cone is occupied (an interior particle, after its
// first ring of neighbours).
template <int D>
Mask occupied_cones(const Vec<D>& x, std::span<const Index> neighbors, const std::vector<Vec<D>>& points,
                    const Box<D>& box, double radius, double cos_half) {
  const auto dirs = surface_directions<D>();
  const Mask all = all_cones<D>();
  Mask m = 0;
  for (Index j : neighbors) {
    if (m == all) break;
    const Vec<D> d = box.displacement(x, points[j]);
    const double r = d.norm();
    if (r > radius) break;
    if (!(r > 0.0)) continue;
    const Vec<D> e = d / r;
    for (std::size_t s = 0; s < dirs.size(); ++s)
      if (dirs[s].dot(e) > cos_half) m |= Mask{1} << s;
  }
  return m;
}

// Axis-aligned patch lattice offsets in units of the spacing, within `radius` (same units):
// hexagonal rows along x, sqrt(3)/2 apart, odd rows shifted by 1/2 (2D); integer points (3D).
template <int D>
void patch_offsets(double radius, std::vector<Vec<D>>& out) {
  out.clear();
  if constexpr (D == 2) {
    const double dy = std::sqrt(3.0) / 2.0;
    const int rows = static_cast<int>(std::floor(radius / dy));
    for (int j = -rows; j <= rows; ++j) {
      const double shift = (j % 2 != 0) ? 0.5 : 0.0;
      const int cols = static_cast<int>(std::ceil(radius)) + 1;
      for (int i = -cols; i <= cols; ++i) {
        const Vec<2> o(i + shift, j * dy);
        if (o.squaredNorm() <= radius * radius && o.squaredNorm() > 0.0) out.push_back(o);
      }
    }
  } else {
    const int k = static_cast<int>(std::floor(radius));
    for (int a = -k; a <= k; ++a)
      for (int b = -k; b <= k; ++b)
        for (int c = -k; c <= k; ++c) {
          const Vec<3> o(a, b, c);
          if (o.squaredNorm() <= radius * radius && o.squaredNorm() > 0.0) out.push_back(o);
        }
  }
}

}  // namespace

template <int D>
std::span<const Vec<D>> surface_directions() {
  static_assert(D == 2 || D == 3);
  if constexpr (D == 2) {
    static const std::vector<Vec<2>> d = make_directions_2d();
    return d;
  } else {
    static const std::vector<Vec<3>> d = make_directions_3d();
    return d;
  }
}

template <int D>
double patch_spacing(double particle_volume) {
  if constexpr (D == 2) return std::sqrt(2.0 * particle_volume / std::sqrt(3.0));
  else return std::cbrt(particle_volume);
}

template <int D>
void add_surface_ghosts(const Particles<D>& fluid, const Box<D>& box, double depth, GhostVelocity ghost_velocity,
                        BoundaryImages<D>& im, const SurfaceGhostOptions& options) {
  const std::size_t n = fluid.size();
  std::vector<double> a(n);
  double a_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double mV = fluid.m[i] * fluid.V[i];
    if (!(mV > 0.0)) throw std::invalid_argument("build_images: a fluid particle has m V <= 0");
    a[i] = patch_spacing<D>(mV);
    a_max = std::max(a_max, a[i]);
  }
  const double cos_half = cone_cos<D>(options);
  const Mask all = all_cones<D>();

  // Occupants: the fluid, then the mirrors already in `im`.
  std::vector<Vec<D>> occupants(fluid.x.begin(), fluid.x.end());
  occupants.insert(occupants.end(), im.x.begin(), im.x.end());
  NeighborSearch<D> search;
  NeighborList around_fluid;
  search.find(occupants, fluid.x, box, options.sector_radius * a_max, SearchMethod::Automatic, true, around_fluid);

  std::vector<Mask> empty_cones;
  im.surface.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Mask occupied =
        occupied_cones<D>(fluid.x[i], around_fluid.of(i), occupants, box, options.sector_radius * a[i], cos_half);
    if ((occupied & all) != all) {
      im.surface.push_back(static_cast<Index>(i));
      empty_cones.push_back(all & ~occupied);
    }
  }
  if (im.surface.empty()) return;

  // Proposals from each surface particle's patch, in its empty cones.
  const auto dirs = surface_directions<D>();
  std::vector<Vec<D>> proposed;
  std::vector<Index> proposer;
  std::vector<Vec<D>> offsets;
  for (std::size_t k = 0; k < im.surface.size(); ++k) {
    const auto i = static_cast<std::size_t>(im.surface[k]);
    patch_offsets<D>(depth / a[i] * (1.0 + 1e-9), offsets);
    for (const Vec<D>& o : offsets) {
      const Vec<D> e = o.normalized();
      bool in_empty_cone = false;
      for (std::size_t s = 0; s < dirs.size() && !in_empty_cone; ++s)
        in_empty_cone = ((empty_cones[k] >> s) & 1u) != 0 && dirs[s].dot(e) > cos_half;
      if (!in_empty_cone) continue;
      proposed.push_back(box.wrap(fluid.x[i] + a[i] * o));
      proposer.push_back(static_cast<Index>(i));
    }
  }

  // Removal: too close to an occupant; then greedy thinning among the survivors (a proposal is
  // accepted unless an accepted one, necessarily earlier, lies within min_distance of its
  // source's spacing); then the inside test, which is the costly one, on the accepted few.
  NeighborList around_ghost;
  search.find(occupants, proposed, box, options.min_distance * a_max, SearchMethod::Automatic, false, around_ghost);
  std::vector<char> keep(proposed.size(), 0);
  for (std::size_t g = 0; g < proposed.size(); ++g) {
    const auto nb = around_ghost.of(g);
    keep[g] = nb.empty() ||
              box.displacement(proposed[g], occupants[nb[0]]).norm() >= options.min_distance * a[proposer[g]];
  }
  NeighborList among;
  search.find(proposed, proposed, box, options.min_distance * a_max, SearchMethod::Automatic, true, among);
  std::vector<Vec<D>> accepted;
  std::vector<Index> accepted_index;
  for (std::size_t g = 0; g < proposed.size(); ++g) {
    if (!keep[g]) continue;
    const double bound = options.min_distance * a[proposer[g]];
    for (Index h : among.of(g)) {
      if (box.displacement(proposed[g], proposed[h]).norm() >= bound) break;
      if (static_cast<std::size_t>(h) < g && keep[h]) {
        keep[g] = 0;
        break;
      }
    }
    if (keep[g]) accepted.push_back(proposed[g]), accepted_index.push_back(static_cast<Index>(g));
  }
  search.find(occupants, accepted, box, options.sector_radius * a_max, SearchMethod::Automatic, false, around_ghost);
  for (std::size_t k = 0; k < accepted.size(); ++k) {
    const double ai = a[proposer[accepted_index[k]]];
    const Mask occupied = occupied_cones<D>(accepted[k], around_ghost.of(k), occupants, box, options.sector_radius * ai, cos_half);
    if ((occupied & all) == all) keep[accepted_index[k]] = 0;
  }

  WlsOptions fit;
  fit.order = 1;
  fit.weight = WeightKind::uniform;
  fit.second_derivatives = false;
  WlsWorkspace<D> workspace;
  std::vector<Index> stencil;
  std::vector<Vec<D>> stencil_offsets;
  std::vector<double> weights;
  for (std::size_t g = 0; g < proposed.size(); ++g) {
    if (!keep[g]) continue;
    const Index src = proposer[g];
    stencil.assign(1, src);
    if (ghost_velocity == GhostVelocity::Linear) {
      for (Index j : around_fluid.of(static_cast<std::size_t>(src))) {
        if (static_cast<int>(stencil.size()) >= max_stencil_size<D>()) break;
        if (static_cast<std::size_t>(j) >= n) continue;  // mirrors carry reflected velocities
        if (box.displacement(fluid.x[src], fluid.x[j]).norm() > options.sector_radius * a[src]) break;
        stencil.push_back(j);
      }
    }
    weights.assign(stencil.size(), 1.0);
    if (stencil.size() > 1) {
      stencil_offsets.clear();
      for (Index j : stencil) stencil_offsets.push_back(box.displacement(proposed[g], fluid.x[j]));
      fit_value<D>(stencil_offsets, fit, workspace, weights);
    }
    im.x.push_back(proposed[g]);
    im.source.push_back(src);
    im.kind.push_back(ImageKind::Ghost);
    im.reflected.push_back(0);
    im.velocity_fluid.insert(im.velocity_fluid.end(), stencil.begin(), stencil.end());
    im.velocity_weights.insert(im.velocity_weights.end(), weights.begin(), weights.end());
    im.velocity_offsets.push_back(static_cast<Index>(im.velocity_fluid.size()));
  }
}

template std::span<const Vec<2>> surface_directions<2>();
template std::span<const Vec<3>> surface_directions<3>();
template double patch_spacing<2>(double);
template double patch_spacing<3>(double);
template void add_surface_ghosts<2>(const Particles<2>&, const Box<2>&, double, GhostVelocity, BoundaryImages<2>&,
                                    const SurfaceGhostOptions&);
template void add_surface_ghosts<3>(const Particles<3>&, const Box<3>&, double, GhostVelocity, BoundaryImages<3>&,
                                    const SurfaceGhostOptions&);

}  // namespace lpm
