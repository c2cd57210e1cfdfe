#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "scene/Lattice.hpp"

using namespace lpm;

namespace {

const double pi = std::acos(-1.0);

template <int D>
double min_distance_to_others(const std::vector<Vec<D>>& pts, std::size_t i) {
  double best = INFINITY;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    if (j != i) best = std::min(best, (pts[j] - pts[i]).norm());
  }
  return best;
}

template <int D>
int count_within(const std::vector<Vec<D>>& pts, const Vec<D>& x, double r) {
  return int(std::count_if(pts.begin(), pts.end(), [&](const Vec<D>& p) { return (p - x).norm() <= r; }));
}

template <int D>
bool has_point(const std::vector<Vec<D>>& pts, const Vec<D>& x, double tol) {
  return std::any_of(pts.begin(), pts.end(), [&](const Vec<D>& p) { return (p - x).norm() < tol; });
}

// Measure of a D-ball; zero for a non-positive radius.
template <int D>
double ball_measure(double r) {
  if (r <= 0.0) return 0.0;
  if constexpr (D == 1) return 2.0 * r;
  if constexpr (D == 2) return pi * r * r;
  return 4.0 / 3.0 * pi * r * r * r;
}

// Largest distance from a lattice point to a corner of its Voronoi cell: half a cell diagonal
// for the square and cubic lattices, the triangle circumradius h/sqrt(3) for the hexagonal one,
// and the octahedral hole h/sqrt(2) for hcp.
double voronoi_radius(LatticeKind kind, double h) {
  switch (kind) {
    case LatticeKind::Uniform: return h / 2.0;
    case LatticeKind::Square: return h / std::sqrt(2.0);
    case LatticeKind::Hexagonal: return h / std::sqrt(3.0);
    case LatticeKind::Cubic: return h * std::sqrt(3.0) / 2.0;
    case LatticeKind::Hcp: return h / std::sqrt(2.0);
  }
  return 0.0;
}

// Voronoi cells of the points inside a shape S cover S eroded by rho and lie inside S dilated by
// rho, so N * cell_volume lies between those two measures. This bound is exact (not statistical)
// and its relative width shrinks like h / R.
struct CountBounds {
  double lower, upper;
};

template <int D>
CountBounds ball_count_bounds(LatticeKind kind, double h, double r_inner, double r_outer) {
  const double rho = voronoi_radius(kind, h);
  const double v = cell_volume(kind, h);
  return {(ball_measure<D>(r_outer - rho) - ball_measure<D>(r_inner + rho)) / v,
          (ball_measure<D>(r_outer + rho) - ball_measure<D>(r_inner - rho)) / v};
}

// Lattice shifts in units of the spacing.
const Vec<2> offsets2[] = {Vec<2>(0.0, 0.0), Vec<2>(0.5, 0.5), Vec<2>(0.123, -0.377), Vec<2>(-0.49, 0.25)};
const Vec<3> offsets3[] = {Vec<3>(0.0, 0.0, 0.0), Vec<3>(0.5, 0.5, 0.5), Vec<3>(0.123, -0.377, 0.31)};

}  // namespace

TEST_CASE("lattice names, dimensions and cell volumes", "[lattice]") {
  CHECK(lattice_kinds() == std::vector<std::string>{"uniform", "square", "hexagonal", "cubic", "hcp"});
  for (const std::string& name : lattice_kinds()) {
    const auto kind = lattice_kind_from_name(name);
    REQUIRE(kind.has_value());
    CHECK(lattice_name(*kind) == name);
  }
  CHECK_FALSE(lattice_kind_from_name("fcc").has_value());
  CHECK(lattice_dimension(LatticeKind::Uniform) == 1);
  CHECK(lattice_dimension(LatticeKind::Hexagonal) == 2);
  CHECK(lattice_dimension(LatticeKind::Hcp) == 3);
  const double h = 0.3;
  CHECK(cell_volume(LatticeKind::Uniform, h) == Approx(0.3));
  CHECK(cell_volume(LatticeKind::Square, h) == Approx(0.09));
  CHECK(cell_volume(LatticeKind::Hexagonal, h) == Approx(0.09 * std::sqrt(3.0) / 2.0));
  CHECK(cell_volume(LatticeKind::Cubic, h) == Approx(0.027));
  CHECK(cell_volume(LatticeKind::Hcp, h) == Approx(0.027 / std::sqrt(2.0)));
}

TEST_CASE("wrong dimension or spacing is rejected", "[lattice]") {
  const Shape<2> disk = Ball<2>{Vec<2>::Zero(), 1.0};
  CHECK_THROWS_AS(lattice_points<2>(LatticeKind::Cubic, 0.1, disk), std::invalid_argument);
  CHECK_THROWS_AS(lattice_points<2>(LatticeKind::Square, 0.0, disk), std::invalid_argument);
  CHECK_THROWS_AS(lattice_points<2>(LatticeKind::Square, -0.1, disk), std::invalid_argument);
  const Shape<1> line = BoxShape<1>{Vec<1>(0.0), Vec<1>(1.0)};
  CHECK_THROWS_AS(lattice_points<1>(LatticeKind::Square, 0.1, line), std::invalid_argument);
}

TEST_CASE("uniform lattice: cell centres, n points in a line of length n h", "[lattice]") {
  const Shape<1> line = BoxShape<1>{Vec<1>(-1.5), Vec<1>(1.5)};
  const double h = 3.0 / 300;
  const auto pts = lattice_points<1>(LatticeKind::Uniform, h, line);
  REQUIRE(pts.size() == 300);
  for (std::size_t i = 0; i < pts.size(); ++i) CHECK(pts[i][0] == Approx(-1.5 + (i + 0.5) * h).margin(1e-13));
  // Any shift keeps n points (half-open rule), including one that puts points on both ends.
  for (double shift : {0.5, 0.25, -0.5, 0.999, 3.0}) {
    CHECK(lattice_points<1>(LatticeKind::Uniform, h, line, Vec<1>(shift * h)).size() == 300);
  }
}

TEST_CASE("square and cubic lattices: a box of n^D cells holds n^D points at the cell centres", "[lattice]") {
  const double h = 0.1;
  const Shape<2> square = BoxShape<2>{Vec<2>(0.0, -0.5), Vec<2>(1.0, 0.7)};  // 10 x 12 cells
  for (const Vec<2>& off : offsets2) {
    CHECK(lattice_points<2>(LatticeKind::Square, h, square, Vec<2>(off * h)).size() == 120);
  }
  const auto pts = lattice_points<2>(LatticeKind::Square, h, square);
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const double i = double(n % 10), j = double(n / 10);  // x fastest
    CHECK(pts[n].isApprox(Vec<2>((i + 0.5) * h, -0.5 + (j + 0.5) * h), 1e-12));
  }
  const Shape<3> cube = BoxShape<3>{Vec<3>(0.0, 0.0, 0.0), Vec<3>(0.5, 0.6, 0.7)};
  for (const Vec<3>& off : offsets3) {
    CHECK(lattice_points<3>(LatticeKind::Cubic, h, cube, Vec<3>(off * h)).size() == 5 * 6 * 7);
  }
}

TEST_CASE("a box whose sides are not whole cells gets floor(L/h) rows centred in it", "[lattice]") {
  const double h = 0.1;
  const Shape<2> box = BoxShape<2>{Vec<2>(0.0, 0.0), Vec<2>(1.05, 0.73)};
  const auto pts = lattice_points<2>(LatticeKind::Square, h, box);
  REQUIRE(pts.size() == 10 * 7);
  Vec<2> mean = Vec<2>::Zero();
  for (const auto& p : pts) mean += p / double(pts.size());
  CHECK(mean.isApprox(Vec<2>(0.525, 0.365), 1e-12));
}

TEST_CASE("hexagonal and hcp: boxes of whole periods hold exactly volume / cell_volume points", "[lattice]") {
  const double h = 0.1;
  const double dy = h * std::sqrt(3.0) / 2.0, dz = h * std::sqrt(2.0 / 3.0);
  const Shape<2> rect = BoxShape<2>{Vec<2>(0.0, 0.0), Vec<2>(12 * h, 8 * dy)};
  for (const Vec<2>& off : offsets2) {
    const auto pts = lattice_points<2>(LatticeKind::Hexagonal, h, rect, Vec<2>(off * h));
    CHECK(pts.size() == 12 * 8);
    CHECK(double(pts.size()) == Approx(12 * h * 8 * dy / cell_volume(LatticeKind::Hexagonal, h)));
  }
  const Shape<3> slab = BoxShape<3>{Vec<3>(0.0, 0.0, 0.0), Vec<3>(6 * h, 4 * dy, 4 * dz)};
  for (const Vec<3>& off : offsets3) {
    CHECK(lattice_points<3>(LatticeKind::Hcp, h, slab, Vec<3>(off * h)).size() == 6 * 4 * 4);
  }
}

TEST_CASE("hexagonal and hcp number density equals 1/cell_volume in the interior", "[lattice]") {
  // In a window of side W not aligned with the lattice each axis holds floor or ceil of W/pitch
  // rows (and each row floor or ceil of W/h points), so the count is off by at most a factor
  // (1 + h/W)^D from W^D / cell_volume.
  const double h = 0.05, W = 1.37;
  SECTION("hexagonal") {
    const auto pts = lattice_points<2>(LatticeKind::Hexagonal, h, Ball<2>{Vec<2>::Zero(), 2.0});
    const BoxShape<2> window{Vec<2>(-0.61, -0.73), Vec<2>(-0.61 + W, -0.73 + W)};
    const auto n = std::count_if(pts.begin(), pts.end(), [&](const Vec<2>& p) { return window.contains(p); });
    const double expected = W * W / cell_volume(LatticeKind::Hexagonal, h);
    CHECK(std::abs(n / expected - 1.0) < std::pow(1.0 + h / W, 2) - 1.0);
  }
  SECTION("hcp") {
    const auto pts = lattice_points<3>(LatticeKind::Hcp, h, Ball<3>{Vec<3>::Zero(), 1.3});
    const BoxShape<3> window{Vec<3>(-0.41, -0.37, -0.29), Vec<3>(0.30, 0.34, 0.42)};
    const Vec<3> side = window.hi - window.lo;
    const auto n = std::count_if(pts.begin(), pts.end(), [&](const Vec<3>& p) { return window.contains(p); });
    const double expected = side.prod() / cell_volume(LatticeKind::Hcp, h);
    CHECK(std::abs(n / expected - 1.0) < std::pow(1.0 + h / side.minCoeff(), 3) - 1.0);
  }
}

TEST_CASE("nearest-neighbour distance equals the spacing; interior coordination is the lattice's", "[lattice]") {
  const double h = 0.1, eps = 1e-9 * h;
  struct Case {
    LatticeKind kind;
    int coordination;
  };
  SECTION("1D") {
    const auto pts = lattice_points<1>(LatticeKind::Uniform, h, BoxShape<1>{Vec<1>(0.0), Vec<1>(1.0)});
    for (std::size_t i = 0; i < pts.size(); ++i) CHECK(min_distance_to_others(pts, i) == Approx(h).epsilon(1e-12));
    CHECK(count_within(pts, pts[5], h + eps) == 3);
  }
  SECTION("2D") {
    for (const Case c : {Case{LatticeKind::Square, 4}, Case{LatticeKind::Hexagonal, 6}}) {
      const auto pts = lattice_points<2>(c.kind, h, Ball<2>{Vec<2>(0.3, -0.2), 0.6}, Vec<2>(0.021, 0.037));
      REQUIRE(pts.size() > 100);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        CHECK(min_distance_to_others(pts, i) == Approx(h).epsilon(1e-12));
        if ((pts[i] - Vec<2>(0.3, -0.2)).norm() < 0.6 - 1.5 * h) {
          CHECK(count_within(pts, pts[i], h + eps) == c.coordination + 1);
        }
      }
    }
  }
  SECTION("3D") {
    for (const Case c : {Case{LatticeKind::Cubic, 6}, Case{LatticeKind::Hcp, 12}}) {
      const auto pts = lattice_points<3>(c.kind, h, Ball<3>{Vec<3>::Zero(), 0.35}, Vec<3>(0.011, 0.023, 0.017));
      REQUIRE(pts.size() > 100);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        CHECK(min_distance_to_others(pts, i) == Approx(h).epsilon(1e-12));
        if (pts[i].norm() < 0.35 - 1.5 * h) CHECK(count_within(pts, pts[i], h + eps) == c.coordination + 1);
      }
    }
  }
}

TEST_CASE("hcp stacks ABAB: the layer two above sits directly above, the next one does not", "[lattice]") {
  // fcc (ABC) has the same nearest-neighbour distance and coordination; this tells them apart.
  const double h = 0.1, dz = h * std::sqrt(2.0 / 3.0);
  const auto pts = lattice_points<3>(LatticeKind::Hcp, h, Ball<3>{Vec<3>::Zero(), 0.5});
  int checked = 0;
  for (const auto& p : pts) {
    if (p.norm() > 0.5 - 3.5 * dz) continue;
    CHECK(has_point(pts, Vec<3>(p + Vec<3>(0, 0, 2 * dz)), 1e-9));
    CHECK_FALSE(has_point(pts, Vec<3>(p + Vec<3>(0, 0, dz)), 0.1 * h));
    CHECK_FALSE(has_point(pts, Vec<3>(p + Vec<3>(0, 0, 3 * dz)), 0.1 * h));
    ++checked;
  }
  CHECK(checked > 20);
}

TEST_CASE("disk and sphere counts lie within the Voronoi bounds, shrinking like h/R", "[lattice]") {
  const double R = 1.0;
  for (double h : {R / 10, R / 20, R / 40}) {
    for (LatticeKind kind : {LatticeKind::Square, LatticeKind::Hexagonal}) {
      for (const Vec<2>& off : offsets2) {
        const auto n = double(lattice_points<2>(kind, h, Ball<2>{Vec<2>(0.2, 0.1), R}, Vec<2>(off * h)).size());
        const CountBounds b = ball_count_bounds<2>(kind, h, 0.0, R);
        CHECK(n >= b.lower);
        CHECK(n <= b.upper);
        CHECK(std::abs(n * cell_volume(kind, h) / (pi * R * R) - 1.0) < 3.0 * h / R);
      }
    }
  }
  for (double h : {R / 8, R / 16}) {
    for (LatticeKind kind : {LatticeKind::Cubic, LatticeKind::Hcp}) {
      for (const Vec<3>& off : offsets3) {
        const auto n = double(lattice_points<3>(kind, h, Ball<3>{Vec<3>::Zero(), R}, Vec<3>(off * h)).size());
        const CountBounds b = ball_count_bounds<3>(kind, h, 0.0, R);
        CHECK(n >= b.lower);
        CHECK(n <= b.upper);
        CHECK(std::abs(n * cell_volume(kind, h) / (4.0 / 3.0 * pi * R * R * R) - 1.0) < 3.0 * h / R);
      }
    }
  }
}

TEST_CASE("every point lies inside its shape and none of the shape's lattice points is missed", "[lattice]") {
  // The clipped lattice must be exactly the points of the unclipped lattice over the same
  // bounding box that the shape contains.
  const double h = 0.07;
  const std::vector<Shape<2>> shapes = {
      BoxShape<2>{Vec<2>(-0.3, 0.1), Vec<2>(0.4, 0.55)},
      Ball<2>{Vec<2>(0.1, 0.2), 0.5},
      Shell<2>{Vec<2>(0.1, 0.2), 0.25, 0.5},
      Union<2>{{Ball<2>{Vec<2>(0.0, 0.0), 0.4}, BoxShape<2>{Vec<2>(0.2, -0.1), Vec<2>(0.9, 0.3)}}},
  };
  for (LatticeKind kind : {LatticeKind::Square, LatticeKind::Hexagonal}) {
    for (const auto& shape : shapes) {
      const Box<2> bb = bounding_box(shape);
      const auto all = lattice_points<2>(kind, h, BoxShape<2>{bb.lo, bb.hi}, Vec<2>(0.1 * h, 0.2 * h));
      const auto pts = lattice_points<2>(kind, h, shape, Vec<2>(0.1 * h, 0.2 * h));
      std::vector<Vec<2>> expected;
      for (const auto& p : all) {
        if (contains(shape, p, boundary_tolerance * h)) expected.push_back(p);
      }
      REQUIRE(pts.size() == expected.size());
      for (std::size_t i = 0; i < pts.size(); ++i) CHECK(pts[i] == expected[i]);
    }
  }
}

TEST_CASE("square lattice in a disk is mirror symmetric about the centre", "[lattice]") {
  const Vec<2> c(0.3, -0.1);
  const auto pts = lattice_points<2>(LatticeKind::Square, 0.1, Ball<2>{c, 1.0});
  for (const auto& p : pts) CHECK(has_point(pts, Vec<2>(2 * c - p), 1e-12));
  for (const auto& p : pts) CHECK(has_point(pts, Vec<2>(2 * c[0] - p[0], p[1]), 1e-12));
}

TEST_CASE("union of overlapping disks does not double points in the overlap", "[lattice]") {
  const double R = 0.5, d = 0.4;
  const Union<2> two{{Ball<2>{Vec<2>(0.0, 0.0), R}, Ball<2>{Vec<2>(d, 0.0), R}}};
  // Area of two disks of radius r at distance d: 2 pi r^2 minus the lens.
  const auto union_area = [d](double r) {
    if (r <= 0.0) return 0.0;
    if (d >= 2 * r) return 2 * pi * r * r;
    return 2 * pi * r * r - (2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d));
  };
  for (LatticeKind kind : {LatticeKind::Square, LatticeKind::Hexagonal}) {
    const double h = 0.02;
    const auto pts = lattice_points<2>(kind, h, two);
    const auto in_a = lattice_points<2>(kind, h, Union<2>{{two.parts[0]}});
    double closest = INFINITY;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (std::size_t j = i + 1; j < pts.size(); ++j) closest = std::min(closest, (pts[i] - pts[j]).norm());
    }
    CHECK(closest == Approx(h).epsilon(1e-12));
    // Union of eroded disks is inside the eroded union; the dilated union is the union of dilations.
    const double rho = voronoi_radius(kind, h), v = cell_volume(kind, h);
    CHECK(double(pts.size()) >= union_area(R - rho) / v);
    CHECK(double(pts.size()) <= union_area(R + rho) / v);
    CHECK(pts.size() < 2 * in_a.size());
  }
}

TEST_CASE("annulus and spherical shell exclude the hole; counts within bounds", "[lattice]") {
  const Vec<2> c2(0.1, -0.2);
  const double ri = 0.4, ro = 1.0;
  for (LatticeKind kind : {LatticeKind::Square, LatticeKind::Hexagonal}) {
    for (double h : {0.05, 0.025}) {
      const auto pts = lattice_points<2>(kind, h, Shell<2>{c2, ri, ro});
      for (const auto& p : pts) {
        REQUIRE((p - c2).norm() >= ri - 1e-12);
        REQUIRE((p - c2).norm() < ro);
      }
      const CountBounds b = ball_count_bounds<2>(kind, h, ri, ro);
      CHECK(double(pts.size()) >= b.lower);
      CHECK(double(pts.size()) <= b.upper);
    }
  }
  for (LatticeKind kind : {LatticeKind::Cubic, LatticeKind::Hcp}) {
    const double h = 0.08;
    const auto pts = lattice_points<3>(kind, h, Shell<3>{Vec<3>::Zero(), ri, ro});
    for (const auto& p : pts) {
      REQUIRE(p.norm() >= ri - 1e-12);
      REQUIRE(p.norm() < ro);
    }
    const CountBounds b = ball_count_bounds<3>(kind, h, ri, ro);
    CHECK(double(pts.size()) >= b.lower);
    CHECK(double(pts.size()) <= b.upper);
  }
}

TEST_CASE("fill_particles: m = rho cell_volume, V = 1/rho, ids continue", "[lattice]") {
  const double h = 0.05;
  const auto pts = lattice_points<2>(LatticeKind::Hexagonal, h, Ball<2>{Vec<2>::Zero(), 0.5});
  const double v = cell_volume(LatticeKind::Hexagonal, h);
  Particles<2> p;
  p.push_back(Vec<2>(9, 9), Vec<2>::Zero(), 1.0, 1.0, 1.0, 41, 0);
  fill_particles<2>(
      p, pts, v, [](const Vec<2>&) { return InitialState<2>{2.5, 7.0, Vec<2>(1.0, -2.0)}; }, 3);
  REQUIRE(p.size() == pts.size() + 1);
  for (std::size_t i = 1; i < p.size(); ++i) {
    CHECK(p.m[i] == Approx(2.5 * v).epsilon(1e-15));
    CHECK(p.V[i] == Approx(0.4).epsilon(1e-15));
    CHECK(p.P[i] == 7.0);
    CHECK(p.u[i] == Vec<2>(1.0, -2.0));
    CHECK(p.x[i] == pts[i - 1]);
    CHECK(p.material[i] == 3);
    CHECK(p.id[i] == 41 + std::int64_t(i));
  }

  // Varying density: each mass follows the density at its own position.
  Particles<2> q;
  const auto rho = [](const Vec<2>& x) { return 1.0 + x[0] * x[0]; };
  fill_particles<2>(
      q, pts, v, [&](const Vec<2>& x) { return InitialState<2>{rho(x), 1.0, Vec<2>::Zero()}; }, 0);
  for (std::size_t i = 0; i < q.size(); ++i) {
    CHECK(q.m[i] == Approx(rho(pts[i]) * v).epsilon(1e-15));
    CHECK(q.id[i] == std::int64_t(i));
  }

  CHECK_THROWS_AS(fill_particles<2>(
                      q, pts, v, [](const Vec<2>&) { return InitialState<2>{0.0, 1.0, Vec<2>::Zero()}; }, 0),
                  std::invalid_argument);
}

TEST_CASE("perturbation: reproducible from the seed, uniform in a ball of radius fraction * h", "[lattice]") {
  const double h = 0.01, fraction = 0.2;
  const auto base = lattice_points<2>(LatticeKind::Square, h, BoxShape<2>{Vec<2>(0, 0), Vec<2>(1, 1)});
  REQUIRE(base.size() == 10000);
  auto a = base, b = base, c = base;
  perturb<2>(a, h, {fraction, 42});
  perturb<2>(b, h, {fraction, 42});
  perturb<2>(c, h, {fraction, 43});
  CHECK(a == b);
  CHECK(a != c);

  double max_d = 0.0, mean_d = 0.0;
  Vec<2> mean_vec = Vec<2>::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec<2> d = a[i] - base[i];
    max_d = std::max(max_d, d.norm());
    mean_d += d.norm() / double(a.size());
    mean_vec += d / double(a.size());
  }
  const double r = fraction * h;
  CHECK(max_d <= r * (1 + 1e-12));
  CHECK(max_d > 0.99 * r);
  // Uniform in a disk: E|d| = 2r/3, sd(|d|) = r sqrt(1/2 - 4/9) = 0.236 r; with 10^4 samples
  // the standard error is 0.0024 r, so 0.01 r is four standard errors (and the seed is fixed).
  CHECK(mean_d == Approx(2.0 * r / 3.0).margin(0.01 * r));
  CHECK(mean_vec.norm() < 0.02 * r);  // each component has sd 0.5 r / 100

  auto unmoved = base;
  perturb<2>(unmoved, h, {0.0, 7});
  CHECK(unmoved == base);
  CHECK_THROWS_AS(perturb<2>(unmoved, h, {0.5, 7}), std::invalid_argument);
  CHECK_THROWS_AS(perturb<2>(unmoved, h, {-0.1, 7}), std::invalid_argument);

  auto three = lattice_points<3>(LatticeKind::Hcp, 0.1, Ball<3>{Vec<3>::Zero(), 0.5});
  const auto three_base = three;
  perturb<3>(three, 0.1, {0.3, 1});
  for (std::size_t i = 0; i < three.size(); ++i) CHECK((three[i] - three_base[i]).norm() <= 0.03 * (1 + 1e-12));
}
