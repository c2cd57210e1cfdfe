// Boundary images: exact positions and values of mirrors and ghosts, and one-sided WLS
// derivatives across walls (real neighbour search and operators) converging at the fit's order.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "boundary/Images.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "wls/Operators.hpp"

namespace lpm {
namespace {

constexpr double pi = 3.14159265358979323846;

template <int D>
BoundaryKinds<D> all_sides(BoundaryKind k) {
  BoundaryKinds<D> kinds;
  for (auto& axis : kinds) axis = {k, k};
  return kinds;
}

template <int D>
Box<D> unit_box() {
  Box<D> box;
  box.lo = Vec<D>::Zero();
  box.hi = Vec<D>::Ones();
  return box;
}

template <int D>
void add_particle(Particles<D>& p, const Vec<D>& x, const Vec<D>& u, double V, double P, double m = 1.0) {
  p.push_back(x, u, V, P, m, static_cast<std::int64_t>(p.size()), 0);
}

Particles<1> chain(const std::vector<double>& xs) {
  Particles<1> p;
  for (std::size_t i = 0; i < xs.size(); ++i)
    add_particle<1>(p, Vec<1>::Constant(xs[i]), Vec<1>::Constant(1.0 + i), 2.0 + i, 10.0 + i, 0.1);
  return p;
}

std::vector<double> velocity_component(const Particles<1>& p) {
  std::vector<double> u;
  for (const auto& v : p.u) u.push_back(v[0]);
  return u;
}

TEST_CASE("mirrors of a 1D chain next to walls: positions, sources, values", "[boundary]") {
  // h = 0.1, x_i = 0.05 + 0.1 i; depth 0.3 selects x < 0.3 at the low wall, x > 0.7 at the high.
  std::vector<double> xs;
  for (int i = 0; i < 10; ++i) xs.push_back(0.05 + 0.1 * i);
  const Particles<1> p = chain(xs);
  const auto im = build_images<1>(p, unit_box<1>(), all_sides<1>(BoundaryKind::Wall), 0.3);

  const std::vector<Index> expected_source = {0, 1, 2, 7, 8, 9};
  REQUIRE(im.source == expected_source);
  for (std::size_t i = 0; i < im.size(); ++i) {
    const double xi = xs[im.source[i]];
    CHECK(im.kind[i] == ImageKind::Mirror);
    CHECK(im.reflected[i] == 1);
    CHECK(im.x[i][0] == (xi < 0.5 ? -xi : 2.0 - xi));
  }

  const std::size_t n = p.size(), total = n + im.size();
  std::vector<double> P(total), V(total), u(total);
  extend_pressure<1>(im, p.P, 123.0, P);
  extend_scalar<1>(im, p.V, V);
  extend_velocity<1>(im, velocity_component(p), 0, u);
  for (std::size_t j = 0; j < n; ++j) {
    CHECK(P[j] == p.P[j]);
    CHECK(V[j] == p.V[j]);
    CHECK(u[j] == p.u[j][0]);
  }
  for (std::size_t i = 0; i < im.size(); ++i) {
    const Index s = im.source[i];
    CHECK(P[n + i] == p.P[s]);
    CHECK(V[n + i] == p.V[s]);
    CHECK(u[n + i] == -p.u[s][0]);
  }

  std::vector<double> wrong_size(total + 1);
  CHECK_THROWS_AS(extend_scalar<1>(im, p.V, wrong_size), std::invalid_argument);
  CHECK_THROWS_AS(extend_velocity<1>(im, p.V, 1, std::span<double>(V)), std::invalid_argument);
}

TEST_CASE("mirrors: strictly inside depth, not for particles on the plane, both walls of a thin box",
          "[boundary]") {
  Box<1> box;
  box.lo[0] = 0.0;
  box.hi[0] = 0.4;
  // 0: on the plane (its image would coincide with it); 0.1 and 0.3: within 0.25 of one wall each;
  // 0.2: within 0.25 of both walls, so mirrored across each (never across both: a translation).
  const Particles<1> p = chain({0.0, 0.1, 0.2, 0.3, 0.4});
  BoundaryKinds<1> kinds{{{BoundaryKind::Wall, BoundaryKind::Wall}}};
  const auto im = build_images<1>(p, box, kinds, 0.25);
  REQUIRE(im.size() == 4);
  const std::vector<Index> expected_source = {1, 2, 2, 3};
  CHECK(im.source == expected_source);
  CHECK(im.x[0][0] == -0.1);
  CHECK(im.x[1][0] == -0.2);
  CHECK(im.x[2][0] == 2 * 0.4 - 0.2);
  CHECK(im.x[3][0] == 2 * 0.4 - 0.3);

  // Depth exactly equal to a particle's distance excludes it.
  const auto at_depth = build_images<1>(chain({0.1, 0.2}), box, kinds, 0.1);
  CHECK(at_depth.size() == 0);
}

TEST_CASE("mirrors at 2D corners: across each wall and across both, velocity components by axis", "[boundary]") {
  Particles<2> p;
  add_particle<2>(p, Vec<2>(0.1, 0.2), Vec<2>(1.0, 2.0), 3.0, 4.0);   // near x- and y-lo walls
  add_particle<2>(p, Vec<2>(0.5, 0.9), Vec<2>(5.0, 6.0), 7.0, 8.0);   // near the y-hi wall only
  add_particle<2>(p, Vec<2>(0.5, 0.5), Vec<2>(9.0, 9.0), 9.0, 9.0);   // far from every wall
  const auto im = build_images<2>(p, unit_box<2>(), all_sides<2>(BoundaryKind::Wall), 0.3);
  REQUIRE(im.size() == 4);
  const std::vector<Index> expected_source = {0, 0, 0, 1};
  const std::vector<std::uint8_t> expected_reflected = {1, 2, 3, 2};
  CHECK(im.source == expected_source);
  CHECK(im.reflected == expected_reflected);
  CHECK(im.x[0] == Vec<2>(-0.1, 0.2));
  CHECK(im.x[1] == Vec<2>(0.1, -0.2));
  CHECK(im.x[2] == Vec<2>(-0.1, -0.2));
  CHECK(im.x[3] == Vec<2>(0.5, 2.0 - 0.9));

  std::vector<double> ux, uy, out(p.size() + im.size());
  for (const auto& u : p.u) {
    ux.push_back(u[0]);
    uy.push_back(u[1]);
  }
  extend_velocity<2>(im, ux, 0, out);
  CHECK(std::vector<double>(out.begin() + 3, out.end()) == std::vector<double>{-1.0, 1.0, -1.0, 5.0});
  extend_velocity<2>(im, uy, 1, out);
  CHECK(std::vector<double>(out.begin() + 3, out.end()) == std::vector<double>{2.0, -2.0, -2.0, -6.0});
  extend_pressure<2>(im, p.P, 0.0, out);
  CHECK(std::vector<double>(out.begin() + 3, out.end()) == std::vector<double>{4.0, 4.0, 4.0, 8.0});
}

TEST_CASE("mirrors at a 3D corner: all seven reflections; periodic axes are never mirrored", "[boundary]") {
  Particles<3> p;
  const Vec<3> x(0.1, 0.2, 0.05);
  add_particle<3>(p, x, Vec<3>(1.0, 2.0, 3.0), 1.0, 1.0);
  const auto im = build_images<3>(p, unit_box<3>(), all_sides<3>(BoundaryKind::Wall), 0.3);
  REQUIRE(im.size() == 7);
  std::vector<int> seen(8, 0);
  for (std::size_t i = 0; i < im.size(); ++i) {
    ++seen[im.reflected[i]];
    for (int k = 0; k < 3; ++k) CHECK(im.x[i][k] == ((im.reflected[i] >> k) & 1 ? -x[k] : x[k]));
  }
  CHECK(seen == std::vector<int>{0, 1, 1, 1, 1, 1, 1, 1});
  for (int c = 0; c < 3; ++c) {
    std::vector<double> uc{p.u[0][c]}, out(8);
    extend_velocity<3>(im, uc, c, out);
    for (std::size_t i = 0; i < im.size(); ++i)
      CHECK(out[1 + i] == ((im.reflected[i] >> c) & 1 ? -p.u[0][c] : p.u[0][c]));
  }

  Box<3> box = unit_box<3>();
  box.periodic[0] = true;
  auto kinds = all_sides<3>(BoundaryKind::Wall);
  kinds[0] = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  const auto im_periodic_x = build_images<3>(p, box, kinds, 0.3);
  REQUIRE(im_periodic_x.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK((im_periodic_x.reflected[i] & 1) == 0);
    CHECK(im_periodic_x.x[i][0] == x[0]);
  }
}

TEST_CASE("ghosts in 1D continue the chain at the outermost spacing and fill depth", "[boundary]") {
  // Uniform spacing 0.1 except the last gap, 0.07: ghosts must use the last gap.
  std::vector<double> xs;
  for (int i = 0; i < 9; ++i) xs.push_back(0.05 + 0.1 * i);
  xs.push_back(xs.back() + 0.07);
  Particles<1> p = chain(xs);
  for (std::size_t i = 0; i < p.size(); ++i) p.u[i][0] = 2.0 + 3.0 * p.x[i][0];
  const BoundaryKinds<1> kinds{{{BoundaryKind::Wall, BoundaryKind::FreeSurface}}};
  const double depth = 0.31;
  const double s = xs[9] - xs[8];
  const int expected_ghosts = static_cast<int>(std::floor(depth / s));  // 4 (4.43 spacings)
  REQUIRE(expected_ghosts == 4);

  for (const GhostVelocity gv : {GhostVelocity::Source, GhostVelocity::Linear}) {
    const auto im = build_images<1>(p, unit_box<1>(), kinds, depth, gv);
    REQUIRE(im.size() == 3 + 4);  // three mirrors (x < 0.3) first, then the ghosts
    const std::size_t n = p.size(), first_ghost = 3;
    std::vector<double> P(n + im.size()), V(n + im.size()), u(n + im.size());
    extend_pressure<1>(im, p.P, -2.5, P);
    extend_scalar<1>(im, p.V, V);
    extend_velocity<1>(im, velocity_component(p), 0, u);
    for (int g = 1; g <= 4; ++g) {
      const std::size_t i = first_ghost + g - 1;
      CHECK(im.kind[i] == ImageKind::Ghost);
      CHECK(im.source[i] == 9);
      CHECK(im.reflected[i] == 0);
      CHECK(im.x[i][0] == Approx(xs[9] + g * s).epsilon(0).margin(1e-15));
      CHECK(P[n + i] == -2.5);
      CHECK(V[n + i] == p.V[9]);
      // Source copies the outermost velocity; Linear extrapolates u = 2 + 3x exactly (up to
      // rounding of a 3-point least-squares fit: 1e-13 at values ~5).
      if (gv == GhostVelocity::Source)
        CHECK(u[n + i] == p.u[9][0]);
      else
        CHECK(u[n + i] == Approx(2.0 + 3.0 * im.x[i][0]).epsilon(0).margin(1e-13));
    }
  }

  // Depth below one spacing still marks the surface with one ghost.
  CHECK(build_images<1>(p, unit_box<1>(), kinds, 0.05).size() == 1);
}

TEST_CASE("outflow sides: ghosts placed like vacuum ghosts, copying the outermost state", "[boundary]") {
  std::vector<double> xs;
  for (int i = 0; i < 10; ++i) xs.push_back(0.05 + 0.1 * i);
  Particles<1> p = chain(xs);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.u[i][0] = 1.0 + p.x[i][0];
    p.P[i] = 3.0 + p.x[i][0];
  }
  const BoundaryKinds<1> kinds{{{BoundaryKind::Outflow, BoundaryKind::FreeSurface}}};
  const auto im = build_images<1>(p, unit_box<1>(), kinds, 0.25);
  REQUIRE(im.size() == 4);  // two on each side, low side first
  const std::size_t n = p.size();
  std::vector<double> P(n + im.size()), V(n + im.size()), u(n + im.size());
  extend_pressure<1>(im, p.P, 0.0, P);
  extend_scalar<1>(im, p.V, V);
  extend_velocity<1>(im, velocity_component(p), 0, u);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(im.kind[i] == ImageKind::Outflow);
    CHECK(im.source[i] == 0);
    CHECK(im.x[i][0] == Approx(0.05 - 0.1 * double(i + 1)).epsilon(0).margin(1e-15));
    CHECK(P[n + i] == p.P[0]);  // copied, not the vacuum pressure
    CHECK(V[n + i] == p.V[0]);
    CHECK(u[n + i] == p.u[0][0]);
  }
  for (std::size_t i = 2; i < 4; ++i) {
    CHECK(im.kind[i] == ImageKind::Ghost);
    CHECK(P[n + i] == 0.0);
  }
}

TEST_CASE("ghosts on both free sides of a 1D slab; a lone particle uses m V as its spacing", "[boundary]") {
  const BoundaryKinds<1> free{{{BoundaryKind::FreeSurface, BoundaryKind::FreeSurface}}};
  Box<1> box;
  box.lo[0] = -5.0;
  box.hi[0] = 5.0;
  // Unsorted input: the outermost particles are found by position, not by index.
  const Particles<1> slab = chain({0.3, 0.1, 0.2, 0.0});
  const auto im = build_images<1>(slab, box, free, 0.25);
  REQUIRE(im.size() == 4);
  const std::vector<Index> expected_source = {3, 3, 0, 0};
  CHECK(im.source == expected_source);
  CHECK(im.x[0][0] == Approx(-0.1).margin(1e-15));
  CHECK(im.x[1][0] == Approx(-0.2).margin(1e-15));
  CHECK(im.x[2][0] == Approx(0.4).margin(1e-15));
  CHECK(im.x[3][0] == Approx(0.5).margin(1e-15));

  Particles<1> lone;
  add_particle<1>(lone, Vec<1>::Constant(0.5), Vec<1>::Constant(1.5), 2.0, 1.0, 0.1);  // m V = 0.2
  for (const GhostVelocity gv : {GhostVelocity::Source, GhostVelocity::Linear}) {
    const auto one = build_images<1>(lone, box, free, 0.45, gv);
    REQUIRE(one.size() == 4);
    CHECK(one.x[0][0] == Approx(0.3).margin(1e-15));
    CHECK(one.x[1][0] == Approx(0.1).margin(1e-15));
    CHECK(one.x[2][0] == Approx(0.7).margin(1e-15));
    CHECK(one.x[3][0] == Approx(0.9).margin(1e-15));
    std::vector<double> u(5);
    extend_velocity<1>(one, std::vector<double>{1.5}, 0, u);
    for (int i = 1; i < 5; ++i) CHECK(u[i] == 1.5);  // one point: the fit falls back to the value
  }
}

TEST_CASE("the outermost particle's one-sided derivatives see the vacuum through its ghosts", "[boundary]") {
  // Chain of spacing h; P = 1, u = 2 + 3x. The right order-2 stencil of the outermost particle is
  // its first two ghosts (x0 + h, x0 + 2h), so its derivative is the 3-point one-sided formula
  // (-3 f0 + 4 f1 - f2) / (2h): P_x = -3 (P - P_vacuum) / (2h). The tolerances are rounding of
  // O(1/h) weights at h = 0.05.
  const int n = 20;
  const double h = 1.0 / n;
  std::vector<double> xs;
  for (int i = 0; i < n; ++i) xs.push_back((i + 0.5) * h);
  Particles<1> p = chain(xs);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.P[i] = 1.0;
    p.u[i][0] = 2.0 + 3.0 * p.x[i][0];
  }
  const Box<1> box = unit_box<1>();
  const BoundaryKinds<1> kinds{{{BoundaryKind::Wall, BoundaryKind::FreeSurface}}};
  const double radius = 3.1 * h;
  WlsOptions o;
  o.order = 2;
  o.weight = WeightKind::uniform;
  o.stencil = Stencil{StencilKind::one_sided, 0, +1};
  for (const GhostVelocity gv : {GhostVelocity::Source, GhostVelocity::Linear}) {
    const auto im = build_images(p, box, kinds, radius, gv);  // D deduced from the particles
    std::vector<Vec<1>> sources;
    source_positions<1>(p.x, im, sources);
    const NeighborList nl = find_neighbors<1>(sources, p.x, box, radius, SearchMethod::Automatic, true);
    const auto ops = build_operators<1>(std::span<const Vec<1>>(sources), nl, box, o);
    std::vector<double> P(sources.size()), u(sources.size());
    extend_pressure<1>(im, p.P, 0.0, P);
    extend_velocity<1>(im, velocity_component(p), 0, u);
    const std::size_t last = n - 1;
    CHECK(ops.order_used[last] == 2);
    CHECK(apply<1>(ops, Derivative::x, last, P) == Approx(-1.5 / h).epsilon(1e-12));
    if (gv == GhostVelocity::Source) {
      CHECK(apply<1>(ops, Derivative::x, last, u) == 0.0);  // ghosts repeat the outermost value
    } else {
      CHECK(apply<1>(ops, Derivative::x, last, u) == Approx(3.0).epsilon(1e-10));
      CHECK(apply<1>(ops, Derivative::x, last - 1, u) == Approx(3.0).epsilon(1e-10));
    }
  }
}

TEST_CASE("no images without walls or free surfaces; invalid set-ups are rejected", "[boundary]") {
  Particles<2> p;
  add_particle<2>(p, Vec<2>(0.01, 0.01), Vec<2>::Zero(), 1.0, 1.0);
  Box<2> periodic = unit_box<2>();
  periodic.periodic = {true, true};
  BoundaryImages<2> im;
  build_images<2>(p, periodic, all_sides<2>(BoundaryKind::Periodic), 0.3, im);
  CHECK(im.size() == 0);
  CHECK(im.x.capacity() == 0);  // nothing was even reserved
  std::vector<double> out(1);
  extend_pressure<2>(im, p.P, 0.0, out);
  CHECK(out[0] == p.P[0]);

  CHECK_THROWS_AS(build_images<2>(p, periodic, all_sides<2>(BoundaryKind::Wall), 0.3), std::invalid_argument);
  CHECK_THROWS_AS(build_images<2>(p, unit_box<2>(), all_sides<2>(BoundaryKind::Outflow), 0.3),
                  std::invalid_argument);
  Box<2> periodic_y = unit_box<2>();
  periodic_y.periodic = {false, true};
  CHECK_THROWS_AS(build_images<2>(p, periodic_y, {{{BoundaryKind::FreeSurface, BoundaryKind::FreeSurface},
                                                   {BoundaryKind::Periodic, BoundaryKind::Periodic}}}, 0.3),
                  std::invalid_argument);
  CHECK_THROWS_AS(build_images<2>(p, unit_box<2>(), all_sides<2>(BoundaryKind::Wall), 0.0), std::invalid_argument);
}

// Derivatives across walls with the production neighbour search and operators.
// Fields on the unit box with walls on every side: P = prod_k cos(pi x_k) is even across every
// wall; u_c = sin(pi x_c) prod_{k != c} cos(pi x_k) is odd across the walls normal to c and even
// across the others, exactly the parity the mirrors give. Every second derivative f_aa = -pi^2 f.
template <int D>
double field(const Vec<D>& x, int c) {  // c = -1: P, else u_c
  double f = 1.0;
  for (int k = 0; k < D; ++k) f *= k == c ? std::sin(pi * x[k]) : std::cos(pi * x[k]);
  return f;
}

template <int D>
double field_derivative(const Vec<D>& x, int c, int a) {
  double f = 1.0;
  for (int k = 0; k < D; ++k) {
    const bool odd = k == c;
    if (k == a)
      f *= odd ? pi * std::cos(pi * x[k]) : -pi * std::sin(pi * x[k]);
    else
      f *= odd ? std::sin(pi * x[k]) : std::cos(pi * x[k]);
  }
  return f;
}

struct WallErrors {
  double first = 0.0, second = 0.0;  // max over every field, axis, side and particle whose stencil has an image
  std::size_t stencils_with_images = 0;
  std::size_t below_order_2 = 0;
};

// Cell-centred lattice of n^D particles, spacing 1/n; `parity_right` false extends u as an even
// scalar (wrong on purpose, to show the test can fail).
template <int D>
WallErrors wall_errors(int n, double support, bool parity_right = true) {
  const double h = 1.0 / n;
  Particles<D> p;
  int total = 1;
  for (int k = 0; k < D; ++k) total *= n;
  for (int c = 0; c < total; ++c) {
    Vec<D> x;
    int rest = c;
    for (int k = 0; k < D; ++k) {
      x[k] = (rest % n + 0.5) * h;
      rest /= n;
    }
    Vec<D> u;
    for (int k = 0; k < D; ++k) u[k] = field<D>(x, k);
    add_particle<D>(p, x, u, 1.0, field<D>(x, -1), std::pow(h, D));
  }
  const Box<D> box = unit_box<D>();
  const double radius = support * h;
  const auto im = build_images<D>(p, box, all_sides<D>(BoundaryKind::Wall), radius);
  std::vector<Vec<D>> sources;
  source_positions<D>(p.x, im, sources);
  const NeighborList nl = find_neighbors<D>(sources, p.x, box, radius, SearchMethod::Automatic, true);

  const std::size_t np = p.size(), ns = sources.size();
  std::vector<std::vector<double>> fields;  // P, u_0 .. u_{D-1}, extended
  fields.emplace_back(ns);
  extend_pressure<D>(im, p.P, 0.0, fields.back());
  for (int c = 0; c < D; ++c) {
    std::vector<double> uc(np);
    for (std::size_t i = 0; i < np; ++i) uc[i] = p.u[i][c];
    fields.emplace_back(ns);
    if (parity_right)
      extend_velocity<D>(im, uc, c, fields.back());
    else
      extend_scalar<D>(im, uc, fields.back());
  }

  WallErrors e;
  WlsOptions o;
  o.order = 2;
  o.weight = WeightKind::uniform;
  for (int a = 0; a < D; ++a)
    for (int side : {-1, +1}) {
      o.stencil = Stencil{StencilKind::one_sided, a, side};
      const auto ops = build_operators<D>(std::span<const Vec<D>>(sources), nl, box, o);
      for (std::size_t i = 0; i < np; ++i) {
        bool uses_image = false;
        for (Index j : ops.neighbors_of(i)) uses_image |= static_cast<std::size_t>(j) >= np;
        if (!uses_image) continue;
        ++e.stencils_with_images;
        if (ops.order_used[i] < 2) ++e.below_order_2;
        for (int f = 0; f <= D; ++f) {
          const int c = f - 1;
          const double d1 = apply<D>(ops, first_derivative(a), i, fields[f]);
          const double d2 = apply<D>(ops, second_derivative(a, a), i, fields[f]);
          e.first = std::max(e.first, std::abs(d1 - field_derivative<D>(p.x[i], c, a)));
          e.second = std::max(e.second, std::abs(d2 + pi * pi * field<D>(p.x[i], c)));
        }
      }
    }
  return e;
}

template <int D>
void check_wall_convergence(const std::vector<int>& ns, double support) {
  std::vector<WallErrors> e;
  for (int n : ns) e.push_back(wall_errors<D>(n, support));
  for (std::size_t k = 0; k < ns.size(); ++k) {
    std::printf("boundary walls D=%d n=%4d  stencils with images %6zu  max err f' %.3e  f'' %.3e", D, ns[k],
                e[k].stencils_with_images, e[k].first, e[k].second);
    if (k > 0)
      std::printf("  orders %.2f %.2f", std::log2(e[k - 1].first / e[k].first),
                  std::log2(e[k - 1].second / e[k].second));
    std::printf("\n");
    CHECK(e[k].stencils_with_images > 0);
    CHECK(e[k].below_order_2 == 0);
  }
  // Order-2 fits: first derivatives O(h^2), second O(h); the bounds leave room for the
  // pre-asymptotic ladder (METHOD.md section 4).
  for (std::size_t k = 1; k < ns.size(); ++k) {
    CHECK(std::log2(e[k - 1].first / e[k].first) >= 1.8);
    CHECK(std::log2(e[k - 1].second / e[k].second) >= 0.9);
  }
}

TEST_CASE("1D one-sided order-2 derivatives across walls converge at order 2 (even P, odd u)", "[boundary]") {
  check_wall_convergence<1>({20, 40, 80, 160}, 3.1);
}

TEST_CASE("2D one-sided order-2 derivatives across walls and corners converge", "[boundary]") {
  check_wall_convergence<2>({10, 20, 40}, 2.6);
}

TEST_CASE("an odd velocity extended as an even scalar gives O(1) wall derivative errors", "[boundary]") {
  // The kink at the wall (u_x jumps from pi to -pi across it) does not refine away: this is
  // what the mirror sign buys.
  for (int n : {20, 40, 80}) CHECK(wall_errors<1>(n, 3.1, false).first > 1.0);
}

}  // namespace
}  // namespace lpm
