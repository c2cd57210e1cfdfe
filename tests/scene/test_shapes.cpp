#include <catch2/catch.hpp>

#include "geometry/Shapes.hpp"

using namespace lpm;

TEST_CASE("box is half-open: lower faces in, upper faces out", "[shapes]") {
  const BoxShape<2> box{Vec<2>(0.0, -1.0), Vec<2>(2.0, 1.0)};
  CHECK(box.contains(Vec<2>(0.0, -1.0)));
  CHECK(box.contains(Vec<2>(1.0, 0.0)));
  CHECK_FALSE(box.contains(Vec<2>(2.0, 0.0)));
  CHECK_FALSE(box.contains(Vec<2>(1.0, 1.0)));
  CHECK_FALSE(box.contains(Vec<2>(-1e-15, 0.0)));
  // The tolerance shifts both faces inwards: a point a rounding error below lo is in, one a
  // rounding error below hi is out.
  CHECK(box.contains(Vec<2>(-1e-15, 0.0), 1e-13));
  CHECK_FALSE(box.contains(Vec<2>(2.0 - 1e-15, 0.0), 1e-13));
  const Box<2> bb = box.bounding_box();
  CHECK(bb.lo == box.lo);
  CHECK(bb.hi == box.hi);
}

TEST_CASE("segment is the 1D box", "[shapes]") {
  const Segment line{Vec<1>(-1.0), Vec<1>(1.0)};
  CHECK(line.contains(Vec<1>(-1.0)));
  CHECK_FALSE(line.contains(Vec<1>(1.0)));
}

TEST_CASE("ball and shell are half-open in the radius", "[shapes]") {
  const Ball<3> ball{Vec<3>(1.0, 2.0, 3.0), 0.5};
  CHECK(ball.contains(Vec<3>(1.0, 2.0, 3.0)));
  CHECK(ball.contains(Vec<3>(1.0, 2.0, 3.49)));
  CHECK_FALSE(ball.contains(Vec<3>(1.0, 2.0, 3.5)));
  CHECK(ball.bounding_box().lo.isApprox(Vec<3>(0.5, 1.5, 2.5)));
  CHECK(ball.bounding_box().hi.isApprox(Vec<3>(1.5, 2.5, 3.5)));

  const Shell<2> annulus{Vec<2>(0.0, 0.0), 0.5, 1.0};
  CHECK_FALSE(annulus.contains(Vec<2>(0.0, 0.0)));
  CHECK_FALSE(annulus.contains(Vec<2>(0.0, 0.49)));
  CHECK(annulus.contains(Vec<2>(0.0, 0.5)));
  CHECK(annulus.contains(Vec<2>(0.7, 0.0)));
  CHECK_FALSE(annulus.contains(Vec<2>(0.0, -1.0)));
  CHECK(annulus.bounding_box().hi.isApprox(Vec<2>(1.0, 1.0)));
}

TEST_CASE("a ball and the shell around it hold each point of the larger ball once", "[shapes]") {
  const Ball<2> core{Vec<2>::Zero(), 0.5};
  const Shell<2> rim{Vec<2>::Zero(), 0.5, 1.0};
  const Ball<2> whole{Vec<2>::Zero(), 1.0};
  for (const Vec<2>& x : {Vec<2>(0.5, 0.0), Vec<2>(0.0, -0.5), Vec<2>(0.3, 0.4), Vec<2>(0.6, 0.8), Vec<2>(0.1, 0.2)}) {
    CHECK(int(core.contains(x)) + int(rim.contains(x)) == int(whole.contains(x)));
  }
}

TEST_CASE("union contains a point of any part; its box covers all parts", "[shapes]") {
  const Union<2> u{{Ball<2>{Vec<2>(0.0, 0.0), 1.0}, BoxShape<2>{Vec<2>(2.0, -0.5), Vec<2>(3.0, 0.5)}}};
  CHECK(u.contains(Vec<2>(0.5, 0.0)));
  CHECK(u.contains(Vec<2>(2.5, 0.0)));
  CHECK_FALSE(u.contains(Vec<2>(1.5, 0.0)));
  const Shape<2> s = u;
  CHECK(contains(s, Vec<2>(2.5, 0.0)));
  CHECK(bounding_box(s).lo.isApprox(Vec<2>(-1.0, -1.0)));
  CHECK(bounding_box(s).hi.isApprox(Vec<2>(3.0, 1.0)));
  CHECK_FALSE(Union<2>{}.contains(Vec<2>::Zero()));
}

TEST_CASE("shape names and the dimensions they exist in", "[shapes]") {
  CHECK(shape_kinds() == std::vector<std::string>{"line", "box", "disk", "sphere", "annulus", "shell", "union"});
  CHECK(shape_kind_allowed("line", 1));
  CHECK_FALSE(shape_kind_allowed("line", 2));
  CHECK(shape_kind_allowed("disk", 2));
  CHECK_FALSE(shape_kind_allowed("disk", 3));
  CHECK(shape_kind_allowed("annulus", 2));
  CHECK(shape_kind_allowed("sphere", 3));
  CHECK(shape_kind_allowed("shell", 3));
  CHECK_FALSE(shape_kind_allowed("shell", 2));
  for (int d = 1; d <= 3; ++d) {
    CHECK(shape_kind_allowed("box", d));
    CHECK(shape_kind_allowed("union", d));
  }
  CHECK_FALSE(shape_kind_allowed("cylinder", 3));
}
