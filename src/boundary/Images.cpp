#include "boundary/Images.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "boundary/FreeSurface.hpp"
#include "wls/Fit.hpp"

namespace lpm {

template <int D>
void BoundaryImages<D>::clear() {
  x.clear();
  source.clear();
  kind.clear();
  reflected.clear();
  velocity_offsets.assign(1, 0);
  velocity_fluid.clear();
  velocity_weights.clear();
  surface.clear();
}

namespace {

template <int D>
void push_image(BoundaryImages<D>& im, const Vec<D>& x, std::size_t source, ImageKind kind, std::uint8_t reflected) {
  im.x.push_back(x);
  im.source.push_back(static_cast<Index>(source));
  im.kind.push_back(kind);
  im.reflected.push_back(reflected);
  im.velocity_offsets.push_back(static_cast<Index>(im.velocity_fluid.size()));
}

template <int D>
void add_mirrors(const Particles<D>& fluid, const Box<D>& box, const BoundaryKinds<D>& kinds, double depth,
                 BoundaryImages<D>& im) {
  for (std::size_t i = 0; i < fluid.size(); ++i) {
    const Vec<D>& xi = fluid.x[i];
    // Per axis, the coordinates an image may take: choice 0 keeps x_k, the others reflect it
    // across a near wall (two in a box thinner than 2 depth). Every combination but all-zero is
    // an image; one side per axis, since reflecting across both parallel walls is a translation.
    std::array<std::array<double, 3>, D> coord;
    std::array<int, D> count;
    int combinations = 1;
    for (int k = 0; k < D; ++k) {
      coord[k][0] = xi[k];
      count[k] = 1;
      for (int s = 0; s < 2; ++s) {
        if (kinds[k][s] != BoundaryKind::Wall) continue;
        const double plane = s == 0 ? box.lo[k] : box.hi[k];
        const double d = s == 0 ? xi[k] - plane : plane - xi[k];
        if (d > 0.0 && d < depth) coord[k][count[k]++] = 2.0 * plane - xi[k];
      }
      combinations *= count[k];
    }
    for (int c = 1; c < combinations; ++c) {
      Vec<D> y;
      std::uint8_t reflected = 0;
      int rest = c;
      for (int k = 0; k < D; ++k) {
        const int pick = rest % count[k];
        rest /= count[k];
        y[k] = coord[k][pick];
        if (pick != 0) reflected |= static_cast<std::uint8_t>(1u << k);
      }
      push_image(im, y, i, ImageKind::Mirror, reflected);
    }
  }
}

// Indices of the (up to) three particles farthest out on `side` (-1 low, +1 high), outermost first.
struct Outermost {
  std::array<std::size_t, 3> index{};
  int count = 0;
};

Outermost outermost_particles(const std::vector<Vec<1>>& x, int side) {
  Outermost o;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double key = side * x[i][0];
    int at = o.count;
    while (at > 0 && side * x[o.index[at - 1]][0] < key) --at;
    if (at >= 3) continue;
    for (int j = std::min(o.count, 2); j > at; --j) o.index[j] = o.index[j - 1];
    o.index[at] = i;
    o.count = std::min(o.count + 1, 3);
  }
  return o;
}

// Adds fluid particle i to images.surface, which stays ascending and without repeats.
void add_surface_particle(BoundaryImages<1>& im, std::size_t i) {
  im.surface.push_back(static_cast<Index>(i));
  std::sort(im.surface.begin(), im.surface.end());
  im.surface.erase(std::unique(im.surface.begin(), im.surface.end()), im.surface.end());
}

void add_ghosts(const Particles<1>& fluid, int side, double depth, GhostVelocity ghost_velocity, ImageKind kind,
                WlsWorkspace<1>& workspace, BoundaryImages<1>& im) {
  const Outermost out = outermost_particles(fluid.x, side);
  const std::size_t s0 = out.index[0];
  const double x0 = fluid.x[s0][0];
  const double gap = out.count > 1 ? std::abs(x0 - fluid.x[out.index[1]][0]) : 0.0;
  const double spacing = gap > 0.0 ? gap : fluid.m[s0] * fluid.V[s0];
  if (!(spacing > 0.0)) throw std::invalid_argument("build_images: outermost particle has no spacing (m V <= 0)");
  // The relative slack keeps a ghost that lies at exactly depth in exact arithmetic.
  const int ghosts = std::max(1, static_cast<int>(std::floor(depth / spacing * (1.0 + 1e-9))));

  WlsOptions fit;
  fit.order = 1;
  fit.weight = WeightKind::uniform;
  const int fit_points = ghost_velocity == GhostVelocity::Linear ? out.count : 1;
  std::array<Vec<1>, 3> offsets;
  std::array<double, 3> weights{};
  for (int g = 1; g <= ghosts; ++g) {
    const Vec<1> xg = Vec<1>::Constant(x0 + side * g * spacing);
    for (int j = 0; j < fit_points; ++j) offsets[j] = fluid.x[out.index[j]] - xg;
    if (fit_points == 1) {
      weights[0] = 1.0;
    } else {
      fit_value<1>(std::span<const Vec<1>>(offsets.data(), fit_points), fit, workspace,
                   std::span<double>(weights.data(), fit_points));
    }
    for (int j = 0; j < fit_points; ++j) {
      im.velocity_fluid.push_back(static_cast<Index>(out.index[j]));
      im.velocity_weights.push_back(weights[j]);
    }
    push_image(im, xg, s0, kind, 0);
  }
  if (kind == ImageKind::Ghost) add_surface_particle(im, s0);
}

template <int D>
void check_size(const BoundaryImages<D>& images, std::span<const double> fluid, std::span<double> out,
                const char* who) {
  if (out.size() != fluid.size() + images.size())
    throw std::invalid_argument(std::string(who) + ": output size " + std::to_string(out.size()) +
                                " != fluid " + std::to_string(fluid.size()) + " + images " +
                                std::to_string(images.size()));
}

}  // namespace

template <int D>
void build_images(const Particles<D>& fluid, const Box<D>& box,
                  const std::type_identity_t<BoundaryKinds<D>>& kinds, double depth, BoundaryImages<D>& images,
                  GhostVelocity ghost_velocity, FreeSideImages free_sides) {
  images.clear();
  bool any_wall = false, any_free = false, any_outflow = false, any_periodic = false;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      if (kinds[k][s] == BoundaryKind::Periodic) {
        any_periodic = true;
        continue;
      }
      if (box.periodic[k])
        throw std::invalid_argument("build_images: axis " + std::to_string(k) +
                                    " is periodic in the box but has a wall or free side");
      any_wall |= kinds[k][s] == BoundaryKind::Wall;
      any_free |= kinds[k][s] == BoundaryKind::FreeSurface;
      any_outflow |= kinds[k][s] == BoundaryKind::Outflow;
    }
  if (!any_wall && !any_free && !any_outflow) return;
  if (!(depth > 0.0)) throw std::invalid_argument("build_images: depth must be > 0");
  if constexpr (D > 1) {
    if (any_outflow) throw std::invalid_argument("build_images: outflow sides are implemented in 1D only");
    if (any_free && any_periodic)
      throw std::invalid_argument("build_images: a free surface in 2D/3D needs a box without periodic axes");
  }
  if (fluid.size() == 0) return;
  if (any_wall) add_mirrors<D>(fluid, box, kinds, depth, images);
  if constexpr (D > 1) {
    if (any_free) add_surface_ghosts<D>(fluid, box, depth, ghost_velocity, images, {}, free_sides);
  } else {
    any_free |= any_outflow;
    if (any_free) {
      WlsWorkspace<1> workspace;
      for (int s = 0; s < 2; ++s) {
        const int side = s == 0 ? -1 : +1;
        if (kinds[0][s] == BoundaryKind::FreeSurface && free_sides == FreeSideImages::SurfaceOnly)
          add_surface_particle(images, outermost_particles(fluid.x, side).index[0]);
        else if (kinds[0][s] == BoundaryKind::FreeSurface || kinds[0][s] == BoundaryKind::Outflow)
          add_ghosts(fluid, side, depth, ghost_velocity,
                     kinds[0][s] == BoundaryKind::Outflow ? ImageKind::Outflow : ImageKind::Ghost, workspace, images);
      }
    }
  }
}

template <int D>
BoundaryImages<D> build_images(const Particles<D>& fluid, const Box<D>& box,
                               const std::type_identity_t<BoundaryKinds<D>>& kinds, double depth,
                               GhostVelocity ghost_velocity) {
  BoundaryImages<D> images;
  build_images(fluid, box, kinds, depth, images, ghost_velocity);
  return images;
}

template <int D>
void source_positions(std::span<const Vec<D>> fluid, const BoundaryImages<D>& images, std::vector<Vec<D>>& out) {
  out.assign(fluid.begin(), fluid.end());
  out.insert(out.end(), images.x.begin(), images.x.end());
}

template <int D>
void extend_scalar(const BoundaryImages<D>& images, std::span<const double> fluid, std::span<double> out) {
  check_size(images, fluid, out, "extend_scalar");
  std::copy(fluid.begin(), fluid.end(), out.begin());
  const std::size_t n = fluid.size();
  for (std::size_t i = 0; i < images.size(); ++i) out[n + i] = fluid[images.source[i]];
}

template <int D>
void extend_pressure(const BoundaryImages<D>& images, std::span<const double> fluid, double p_vacuum,
                     std::span<double> out) {
  check_size(images, fluid, out, "extend_pressure");
  std::copy(fluid.begin(), fluid.end(), out.begin());
  const std::size_t n = fluid.size();
  for (std::size_t i = 0; i < images.size(); ++i)
    out[n + i] = images.kind[i] == ImageKind::Ghost ? p_vacuum : fluid[images.source[i]];
}

template <int D>
void extend_velocity(const BoundaryImages<D>& images, std::span<const double> fluid, int component,
                     std::span<double> out) {
  check_size(images, fluid, out, "extend_velocity");
  if (component < 0 || component >= D) throw std::invalid_argument("extend_velocity: component out of range");
  std::copy(fluid.begin(), fluid.end(), out.begin());
  const std::size_t n = fluid.size();
  const auto bit = static_cast<std::uint8_t>(1u << component);
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (images.kind[i] == ImageKind::Mirror) {
      const double v = fluid[images.source[i]];
      out[n + i] = (images.reflected[i] & bit) != 0 ? -v : v;
    } else {
      double v = 0.0;
      for (Index r = images.velocity_offsets[i]; r < images.velocity_offsets[i + 1]; ++r)
        v += images.velocity_weights[r] * fluid[images.velocity_fluid[r]];
      out[n + i] = v;
    }
  }
}

#define LPM_BOUNDARY_INSTANTIATE(D)                                                                                 \
  template struct BoundaryImages<D>;                                                                                \
  template void build_images<D>(const Particles<D>&, const Box<D>&, const std::type_identity_t<BoundaryKinds<D>>&,   \
                                double, BoundaryImages<D>&, GhostVelocity, FreeSideImages);                         \
  template BoundaryImages<D> build_images<D>(const Particles<D>&, const Box<D>&,                                    \
                                             const std::type_identity_t<BoundaryKinds<D>>&, double, GhostVelocity); \
  template void source_positions<D>(std::span<const Vec<D>>, const BoundaryImages<D>&, std::vector<Vec<D>>&);       \
  template void extend_scalar<D>(const BoundaryImages<D>&, std::span<const double>, std::span<double>);             \
  template void extend_pressure<D>(const BoundaryImages<D>&, std::span<const double>, double, std::span<double>);   \
  template void extend_velocity<D>(const BoundaryImages<D>&, std::span<const double>, int, std::span<double>);

LPM_BOUNDARY_INSTANTIATE(1)
LPM_BOUNDARY_INSTANTIATE(2)
LPM_BOUNDARY_INSTANTIATE(3)

}  // namespace lpm
