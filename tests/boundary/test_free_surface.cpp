// Free-surface ghosts in 2D and 3D (boundary/FreeSurface.hpp) on lattice disks and balls:
// which particles are surface particles, where the ghosts land, the thinning bound, states, and a
// uniform liquid at rest at the vacuum pressure that must stay at rest.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "boundary/FreeSurface.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "scene/Lattice.hpp"
#include "time/NativeStepper.hpp"

namespace lpm {
namespace {

template <int D>
BoundaryKinds<D> free_sides() {
  BoundaryKinds<D> k;
  for (auto& a : k) a = {BoundaryKind::FreeSurface, BoundaryKind::FreeSurface};
  return k;
}

template <int D>
Box<D> open_box(double half) {
  Box<D> b;
  b.lo = Vec<D>::Constant(-half);
  b.hi = Vec<D>::Constant(half);
  return b;
}

// Lattice points of spacing h in the ball of radius R about the origin, as particles at rest with
// V = 1, m = cell volume, P = 0.
template <int D>
Particles<D> lattice_ball(LatticeKind kind, double h, double R) {
  const auto x = lattice_points<D>(kind, h, Shape<D>{Ball<D>{Vec<D>::Zero(), R}});
  Particles<D> p;
  for (std::size_t i = 0; i < x.size(); ++i)
    p.push_back(x[i], Vec<D>::Zero(), 1.0, 0.0, cell_volume(kind, h), static_cast<std::int64_t>(i), 0);
  return p;
}

// Distance from x to the nearest of `points`.
template <int D>
double nearest(const Vec<D>& x, const std::vector<Vec<D>>& points) {
  double d = 1e300;
  for (const auto& y : points) d = std::min(d, (y - x).norm());
  return d;
}

// The hexagonal (2D, rows along x) or cubic (3D) lattice of spacing h through x0, within radius
// `extent` of the origin.
template <int D>
std::vector<Vec<D>> lattice_continuation(const Vec<D>& x0, double h, double extent) {
  std::vector<Vec<D>> out;
  const int k = static_cast<int>(std::ceil(2 * extent / h)) + 2;
  if constexpr (D == 2) {
    for (int j = -k; j <= k; ++j)
      for (int i = -k; i <= k; ++i) {
        const Vec<2> y = x0 + h * Vec<2>(i + (j % 2 != 0 ? 0.5 : 0.0), j * std::sqrt(3.0) / 2);
        if (y.norm() <= extent) out.push_back(y);
      }
  } else {
    for (int a = -k; a <= k; ++a)
      for (int b = -k; b <= k; ++b)
        for (int c = -k; c <= k; ++c) {
          const Vec<3> y = x0 + h * Vec<3>(a, b, c);
          if (y.norm() <= extent) out.push_back(y);
        }
  }
  return out;
}

template <int D>
void check_lattice_ball(LatticeKind kind, double h, double R, double depth) {
  const Particles<D> p = lattice_ball<D>(kind, h, R);
  const BoundaryImages<D> im = build_images<D>(p, open_box<D>(4 * R), free_sides<D>(), depth);
  INFO(D << "D, " << p.size() << " particles, " << im.size() << " ghosts, " << im.surface.size() << " surface");
  REQUIRE(im.size() > 0);
  const double a = patch_spacing<D>(cell_volume(kind, h));
  REQUIRE(a == Approx(h).epsilon(1e-12));  // the patch lattice is the fluid's own

  // Surface particles: every outermost one (within h/2 of the radius), none deeper than the
  // cone radius 2a plus one spacing (every cone there meets a lattice neighbour).
  std::vector<char> is_surface(p.size(), 0);
  for (Index i : im.surface) is_surface[i] = 1;
  CHECK(std::is_sorted(im.surface.begin(), im.surface.end()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.x[i].norm();
    if (r > R - 0.5 * h) CHECK(is_surface[i]);
    if (r < R - 3.0 * h) CHECK(!is_surface[i]);
  }

  // Ghosts: on the continuation of the lattice (the patches coincide with it), outside the ball
  // (lattice points inside it are fluid), never closer than 0.7 a to fluid or to each other, and
  // filling the band R <= r < R + depth - a (each sits within depth of some surface particle).
  const auto all_sites = lattice_continuation<D>(p.x[0], h, R + depth + 2 * h);
  double worst_site = 0.0, min_fluid = 1e300, min_ghost = 1e300, min_r = 1e300;
  for (std::size_t g = 0; g < im.size(); ++g) {
    CHECK(im.kind[g] == ImageKind::Ghost);
    worst_site = std::max(worst_site, nearest<D>(im.x[g], all_sites));
    min_fluid = std::min(min_fluid, nearest<D>(im.x[g], p.x));
    min_r = std::min(min_r, im.x[g].norm());
    for (std::size_t k = 0; k < g; ++k) min_ghost = std::min(min_ghost, (im.x[k] - im.x[g]).norm());
  }
  INFO("farthest ghost from a site " << worst_site << ", nearest fluid " << min_fluid << ", nearest ghost "
                                     << min_ghost << ", smallest ghost radius " << min_r);
  CHECK(worst_site < 1e-9 * h);
  CHECK(min_fluid >= 0.7 * a);
  CHECK(min_ghost >= 0.7 * a);
  CHECK(min_r >= R - 1e-9);
  std::size_t band = 0, missing = 0;
  for (const auto& s : all_sites) {
    const double r = s.norm();
    if (r < R || r >= R + depth - a) continue;
    ++band;
    if (nearest<D>(s, im.x) > 1e-9 * h) ++missing;
  }
  INFO(missing << " of " << band << " band sites without a ghost");
  CHECK(band > 0);
  CHECK(missing == 0);
}

}  // namespace

TEST_CASE("2D free surface: a hexagonal lattice disk gets the lattice's continuation as ghosts", "[boundary][free]") {
  check_lattice_ball<2>(LatticeKind::Hexagonal, 0.1, 1.0, 2.6 * 0.1);
}

TEST_CASE("3D free surface: a cubic lattice ball gets the lattice's continuation as ghosts", "[boundary][free]") {
  check_lattice_ball<3>(LatticeKind::Cubic, 0.2, 1.0, 2.6 * 0.2);
}

TEST_CASE("free surface on other lattices: surface particles, the bound and no ghost inside", "[boundary][free]") {
  // Square (2D) and hcp (3D) lattices do not match the patch lattice: ghosts are thinned
  // proposals; the distance bound and the surface classification must still hold.
  auto check = [](const auto& p, const auto& im, double h, double R, double a) {
    std::vector<char> is_surface(p.size(), 0);
    for (Index i : im.surface) is_surface[i] = 1;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.x[i].norm();
      if (r > R - 0.5 * h) CHECK(is_surface[i]);
      if (r < R - 3.0 * h) CHECK(!is_surface[i]);
    }
    for (std::size_t g = 0; g < im.size(); ++g) {
      CHECK(im.x[g].norm() > R - 0.3 * h);
      for (const auto& y : p.x) CHECK((y - im.x[g]).norm() >= 0.7 * a * (1 - 1e-12));
      for (std::size_t k = 0; k < g; ++k) CHECK((im.x[k] - im.x[g]).norm() >= 0.7 * a * (1 - 1e-12));
    }
  };
  {
    const double h = 0.1, R = 1.0;
    const auto p = lattice_ball<2>(LatticeKind::Square, h, R);
    const auto im = build_images<2>(p, open_box<2>(4), free_sides<2>(), 2.6 * h);
    check(p, im, h, R, patch_spacing<2>(h * h));
  }
  {
    const double h = 0.2, R = 1.0;
    const auto p = lattice_ball<3>(LatticeKind::Hcp, h, R);
    const auto im = build_images<3>(p, open_box<3>(4), free_sides<3>(), 2.6 * h);
    check(p, im, h, R, patch_spacing<3>(cell_volume(LatticeKind::Hcp, h)));
  }
}

TEST_CASE("free sides, surface only: the same surface particles and mirrors, no ghosts", "[boundary][free]") {
  const double h = 0.1;
  auto p = lattice_ball<2>(LatticeKind::Hexagonal, h, 1.0);
  for (auto& x : p.x) x[0] += 0.5;  // the disk crosses the wall at x = 1
  BoundaryKinds<2> kinds = free_sides<2>();
  kinds[0][1] = BoundaryKind::Wall;
  Box<2> box = open_box<2>(4);
  box.hi[0] = 1.0;
  BoundaryImages<2> all, surface_only;
  build_images<2>(p, box, kinds, 2.6 * h, all);
  build_images<2>(p, box, kinds, 2.6 * h, surface_only, GhostVelocity::Source, FreeSideImages::SurfaceOnly);
  const auto mirrors = static_cast<std::size_t>(std::count(all.kind.begin(), all.kind.end(), ImageKind::Mirror));
  CHECK(mirrors > 0);
  CHECK(all.size() > mirrors);
  CHECK(surface_only.size() == mirrors);
  CHECK(std::equal(surface_only.x.begin(), surface_only.x.end(), all.x.begin()));
  CHECK(surface_only.surface == all.surface);
  CHECK(!all.surface.empty());
}

TEST_CASE("free-surface ghost states: vacuum pressure, source V, velocity from the fluid", "[boundary][free]") {
  const double h = 0.1, R = 1.0;
  Particles<2> p = lattice_ball<2>(LatticeKind::Hexagonal, h, R);
  // A linear velocity field u = (1 + 2x - y, 3 + x + 4y) and varying V.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec<2>& x = p.x[i];
    p.u[i] = Vec<2>(1 + 2 * x[0] - x[1], 3 + x[0] + 4 * x[1]);
    p.V[i] = 1.0 + 0.1 * x[0];
    p.m[i] = cell_volume(LatticeKind::Hexagonal, h) / p.V[i];  // keeps m V at the lattice's cell
  }
  for (GhostVelocity gv : {GhostVelocity::Source, GhostVelocity::Linear}) {
    const auto im = build_images<2>(p, open_box<2>(4), free_sides<2>(), 2.6 * h, gv);
    const std::size_t n = p.size(), m = n + im.size();
    std::vector<double> P(m), V(m), u0(m), u1(m), ux(n), uy(n);
    for (std::size_t i = 0; i < n; ++i) ux[i] = p.u[i][0], uy[i] = p.u[i][1];
    extend_pressure<2>(im, p.P, -5.0, P);
    extend_scalar<2>(im, p.V, V);
    extend_velocity<2>(im, ux, 0, u0);
    extend_velocity<2>(im, uy, 1, u1);
    double worst = 0.0;
    for (std::size_t g = 0; g < im.size(); ++g) {
      const Index s = im.source[g];
      CHECK(P[n + g] == -5.0);
      CHECK(V[n + g] == p.V[s]);
      const Vec<2>& x = im.x[g];
      if (gv == GhostVelocity::Source) {
        CHECK(u0[n + g] == p.u[s][0]);
        CHECK(u1[n + g] == p.u[s][1]);
      } else {
        // A linear fit reproduces a linear field at the ghost to round-off.
        worst = std::max({worst, std::abs(u0[n + g] - (1 + 2 * x[0] - x[1])), std::abs(u1[n + g] - (3 + x[0] + 4 * x[1]))});
      }
    }
    if (gv == GhostVelocity::Linear) CHECK(worst < 1e-12);
  }
}

TEST_CASE("free surface next to a wall: the mirrors fill the wall side, ghosts the rest", "[boundary][free]") {
  // A half disk resting on the wall y = 0: particles near the wall get mirrors, and no ghost lies
  // within 0.7 a of a mirror or inside the disk or its mirror image (ghosts below the wall are
  // the mirror image of the vacuum beside the contact line).
  const double h = 0.1, R = 1.0;
  Particles<2> full = lattice_ball<2>(LatticeKind::Hexagonal, h, R);
  Particles<2> p;
  for (std::size_t i = 0; i < full.size(); ++i)
    if (full.x[i][1] > 0.0) p.push_back(full.x[i], full.u[i], 1.0, 0.0, full.m[i], full.id[i], 0);
  Box<2> box = open_box<2>(4);
  box.lo[1] = 0.0;
  BoundaryKinds<2> kinds = free_sides<2>();
  kinds[1][0] = BoundaryKind::Wall;
  const auto im = build_images<2>(p, box, kinds, 2.6 * h);
  std::size_t mirrors = 0, ghosts = 0;
  std::vector<Vec<2>> mirror_x;
  for (std::size_t g = 0; g < im.size(); ++g)
    if (im.kind[g] == ImageKind::Mirror) ++mirrors, mirror_x.push_back(im.x[g]);
  for (std::size_t g = 0; g < im.size(); ++g) {
    if (im.kind[g] != ImageKind::Ghost) continue;
    ++ghosts;
    CHECK(im.x[g].norm() > R - 0.3 * h);
    CHECK(nearest<2>(im.x[g], mirror_x) >= 0.7 * h);
  }
  CHECK(mirrors > 0);
  CHECK(ghosts > 0);
  // Surface particles: none of the particles in the bottom row that are well inside the disk.
  for (Index i : im.surface) CHECK(!(p.x[i][1] < 0.1 && std::abs(p.x[i][0]) < R - 3 * h));
}

template <int D>
void check_rest(Particles<D> p, const Box<D>& box, int steps) {
  NativeOptions opt;
  opt.method = SchemeMethod::BeamWarmingLimited;
  opt.support = 2.6;
  opt.vacuum_pressure = 100.0;
  for (auto& P : p.P) P = 100.0;
  const auto x0 = p.x;
  NativeStepper<D> stepper(box, free_sides<D>(), {StiffenedGas{6.0, 7000.0, 0.0}}, opt);
  for (int s = 0; s < steps; ++s) {
    stepper.prepare(p);
    stepper.step(p, stepper.stable_dt(p, 0.5));
  }
  double du = 0.0, dP = 0.0, dx = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    du = std::max(du, p.u[i].norm());
    dP = std::max(dP, std::abs(p.P[i] - 100.0));
    dx = std::max(dx, (p.x[i] - x0[i]).norm());
  }
  INFO(D << "D: max |u| " << du << ", max |dP| " << dP << ", max |dx| " << dx << ", ghosts "
         << stepper.counters().boundary_images);
  CHECK(stepper.counters().boundary_images > 0);
  CHECK(stepper.counters().lowered_to_first_order + stepper.counters().kept_old_state == 0);
  CHECK(du < 1e-9 * 205.0);
  CHECK(dP < 1e-9 * 7000.0);
  CHECK(dx < 1e-9);
}

// Uniform state, P = P_vacuum: every one-sided derivative is that of a constant field (ghosts
// included), O(1e-16 P / h), so velocities stay at round-off. 1e-9 in units of the sound speed 205
// leaves room for accumulation over the steps; a wrong ghost pressure or a missing ghost would
// drive O(1) velocities within one step.
TEST_CASE("a liquid disk and ball at rest at the vacuum pressure stay at rest to round-off", "[boundary][free]") {
  check_rest<2>(lattice_ball<2>(LatticeKind::Hexagonal, 0.1, 1.0), open_box<2>(4), 20);
  check_rest<3>(lattice_ball<3>(LatticeKind::Cubic, 0.25, 1.0), open_box<3>(4), 5);
}

}  // namespace lpm
