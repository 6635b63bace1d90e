// ConvexPolygon: exact properties of squares and right triangles, cleaning of the input
// (orientation, duplicates, collinear points), containment, rigid transforms, and the errors
// a user gets for every kind of invalid polygon.

#include "geometry_test_util.h"
#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/tolerances.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

namespace rubble
{
namespace
{
using test::error_message;
using test::kPi;
using test::mentions;

/// Absolute tolerance for quantities of order 1 built from small integers and halves: the
/// library's shoelace sums are exact or off by a few ulps (ulp(1) = 2.2e-16) per term, and a
/// polygon here has at most 8 terms.
constexpr double kExact = 1e-14;

/// Relative tolerance after a rotation: cos/sin and the rotated coordinates carry a rounding
/// of ~1e-16 each; the moments are sums of ~10 products of them.
constexpr double kRotated = 1e-13;

/// Relative area tolerance far from the origin (required by the contract for rubble scenes
/// that sit at large coordinates, e.g. 1e6 m from the origin).
constexpr double kFarFromOrigin = 1e-9;

ConvexPolygon square(double a, const Vec2& lower = Vec2::Zero())
{
  return ConvexPolygon({lower, lower + Vec2(a, 0), lower + Vec2(a, a), lower + Vec2(0, a)});
}

void expect_vec_near(const Vec2& actual, const Vec2& expected, double tol)
{
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
}

// ---------------------------------------------------------------- exact properties

TEST(ConvexPolygon, SquareProperties)
{
  const double a = 2.0;
  const ConvexPolygon p = square(a);
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_NEAR(p.area(), a * a, kExact);
  expect_vec_near(p.centroid(), Vec2(1.0, 1.0), kExact);
  EXPECT_NEAR(p.second_moment()(0, 0), std::pow(a, 4) / 12.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 1), std::pow(a, 4) / 12.0, kExact);
  EXPECT_NEAR(p.second_moment()(0, 1), 0.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 0), 0.0, kExact);
  EXPECT_NEAR(p.polar_moment(), std::pow(a, 4) / 6.0, kExact);
  EXPECT_NEAR(p.equivalent_diameter(), std::sqrt(4.0 * a * a / kPi), kExact);
  expect_vec_near(p.bounding_box().lower, Vec2(0.0, 0.0), 0.0);
  expect_vec_near(p.bounding_box().upper, Vec2(a, a), 0.0);
  EXPECT_NEAR(p.circumradius(), a / std::sqrt(2.0), kExact);
  EXPECT_NEAR(p.length_scale(), a * std::sqrt(2.0), kExact);
  EXPECT_NEAR(p.perimeter(), 4.0 * a, kExact);
}

TEST(ConvexPolygon, UnitSquare)
{
  const ConvexPolygon p = square(1.0);
  EXPECT_NEAR(p.area(), 1.0, kExact);
  expect_vec_near(p.centroid(), Vec2(0.5, 0.5), kExact);
  EXPECT_NEAR(p.second_moment()(0, 0), 1.0 / 12.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 1), 1.0 / 12.0, kExact);
  EXPECT_NEAR(p.second_moment()(0, 1), 0.0, kExact);
  EXPECT_NEAR(p.equivalent_diameter(), std::sqrt(4.0 / kPi), kExact);
  EXPECT_NEAR(p.circumradius(), std::sqrt(0.5), kExact);
}

// Right triangle with legs b along +x and h along +y, right angle at the origin.
// About the centroid: Ixx = b h^3 / 36, Iyy = h b^3 / 36, and the product integral
// ∫ (x - xc)(y - yc) dA = b^2 h^2 / 24 - A xc yc = -b^2 h^2 / 72, so with the header's
// inertia sign (Ixy = -∫ ...) the off-diagonal entry is +b^2 h^2 / 72.
TEST(ConvexPolygon, RightTriangleProperties)
{
  const double b = 3.0, h = 2.0;
  const ConvexPolygon p({{0, 0}, {b, 0}, {0, h}});
  EXPECT_EQ(p.n_vertices(), 3u);
  EXPECT_NEAR(p.area(), 0.5 * b * h, kExact);
  expect_vec_near(p.centroid(), Vec2(b / 3.0, h / 3.0), kExact);
  EXPECT_NEAR(p.second_moment()(0, 0), b * h * h * h / 36.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 1), h * b * b * b / 36.0, kExact);
  EXPECT_NEAR(p.second_moment()(0, 1), b * b * h * h / 72.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 0), b * b * h * h / 72.0, kExact);
  EXPECT_NEAR(p.equivalent_diameter(), std::sqrt(4.0 * 0.5 * b * h / kPi), kExact);
  expect_vec_near(p.bounding_box().lower, Vec2(0.0, 0.0), 0.0);
  expect_vec_near(p.bounding_box().upper, Vec2(b, h), 0.0);
  // Distances from the centroid (1, 2/3): to (0,0) sqrt(13)/3, to (3,0) sqrt(40)/3, to
  // (0,2) 5/3; the largest is sqrt(40)/3.
  EXPECT_NEAR(p.circumradius(), std::sqrt(40.0) / 3.0, kExact);
  EXPECT_NEAR(p.perimeter(), b + h + std::sqrt(b * b + h * h), kExact);
}

// Mirroring x -> -x flips the sign of the product moment and keeps the diagonal.
TEST(ConvexPolygon, MirroredRightTriangleFlipsProductMoment)
{
  const double b = 3.0, h = 2.0;
  const ConvexPolygon p({{0, 0}, {0, h}, {-b, 0}});
  EXPECT_NEAR(p.area(), 0.5 * b * h, kExact);
  expect_vec_near(p.centroid(), Vec2(-b / 3.0, h / 3.0), kExact);
  EXPECT_NEAR(p.second_moment()(0, 0), b * h * h * h / 36.0, kExact);
  EXPECT_NEAR(p.second_moment()(1, 1), h * b * b * b / 36.0, kExact);
  EXPECT_NEAR(p.second_moment()(0, 1), -b * b * h * h / 72.0, kExact);
}

// ---------------------------------------------------------------- cleaning of the input

TEST(ConvexPolygon, ClockwiseInputIsReorientedCounterClockwise)
{
  const ConvexPolygon p({{0, 0}, {0, 1}, {1, 1}, {1, 0}});
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_GT(test::shoelace_area(p.vertices()), 0.0);
  EXPECT_TRUE(test::strictly_convex_ccw(p.vertices()));
  EXPECT_NEAR(p.area(), 1.0, kExact);
  expect_vec_near(p.centroid(), Vec2(0.5, 0.5), kExact);
  // Same vertex set as the input.
  for (const Vec2& corner : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)})
  {
    int found = 0;
    for (const Vec2& v : p.vertices())
      found += v == corner ? 1 : 0;
    EXPECT_EQ(found, 1) << corner.transpose();
  }
}

TEST(ConvexPolygon, ClockwiseTriangleKeepsItsProperties)
{
  const ConvexPolygon ccw({{0, 0}, {3, 0}, {0, 2}});
  const ConvexPolygon cw({{0, 2}, {3, 0}, {0, 0}});
  EXPECT_GT(test::shoelace_area(cw.vertices()), 0.0);
  EXPECT_NEAR(cw.area(), ccw.area(), kExact);
  expect_vec_near(cw.centroid(), ccw.centroid(), kExact);
  EXPECT_NEAR((cw.second_moment() - ccw.second_moment()).norm(), 0.0, kExact);
}

TEST(ConvexPolygon, DuplicateVerticesAreRemoved)
{
  // Repeated consecutive vertices, and the first vertex repeated at the end (closed loop).
  const ConvexPolygon p({{0, 0}, {0, 0}, {1, 0}, {1, 1}, {1, 1}, {1, 1}, {0, 1}, {0, 0}});
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_NEAR(p.area(), 1.0, kExact);
  expect_vec_near(p.centroid(), Vec2(0.5, 0.5), kExact);
}

TEST(ConvexPolygon, NearDuplicateWithinToleranceIsMerged)
{
  // 0.1 x kDuplicateVertexTolerance of the diagonal apart: one vertex.
  const double tiny = 0.1 * geometry::kDuplicateVertexTolerance;
  const ConvexPolygon p({{0, 0}, {1, 0}, {1, tiny}, {1, 1}, {0, 1}});
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_NEAR(p.area(), 1.0, kExact);
}

TEST(ConvexPolygon, CollinearVerticesAreRemoved)
{
  // Edge midpoints of the unit square, and an extra point on the bottom edge.
  const ConvexPolygon p(
      {{0, 0}, {0.25, 0}, {0.5, 0}, {1, 0}, {1, 0.5}, {1, 1}, {0.5, 1}, {0, 1}, {0, 0.5}});
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_NEAR(p.area(), 1.0, kExact);
  expect_vec_near(p.centroid(), Vec2(0.5, 0.5), kExact);
  EXPECT_TRUE(test::strictly_convex_ccw(p.vertices()));
}

// ---------------------------------------------------------------- containment

TEST(ConvexPolygon, Contains)
{
  const ConvexPolygon p = square(1.0);
  EXPECT_TRUE(p.contains({0.5, 0.5}));    // inside
  EXPECT_TRUE(p.contains({1.0, 0.3}));    // on an edge
  EXPECT_TRUE(p.contains({0.4, 0.0}));    // on another edge
  EXPECT_TRUE(p.contains({1.0, 1.0}));    // on a vertex
  EXPECT_FALSE(p.contains({1.5, 0.5}));   // outside, beside an edge
  EXPECT_FALSE(p.contains({-0.1, -0.1})); // outside, beyond a vertex
  EXPECT_FALSE(p.contains({0.5, 2.0}));
  // Just outside: 1e-6 is far above kContainsTolerance (1e-12 of the diagonal).
  EXPECT_FALSE(p.contains({1.0 + 1e-6, 0.5}));
  // Just inside the tolerance band counts as on the boundary.
  EXPECT_TRUE(p.contains({1.0 + 0.1 * geometry::kContainsTolerance, 0.5}));

  const ConvexPolygon t({{0, 0}, {3, 0}, {0, 2}});
  EXPECT_TRUE(t.contains({1.5, 1.0})); // midpoint of the hypotenuse
  EXPECT_TRUE(t.contains(t.centroid()));
  EXPECT_FALSE(t.contains({1.6, 1.0}));
}

// ---------------------------------------------------------------- transforms

TEST(ConvexPolygon, TransformedMovesCentroidAndKeepsAreaAndMoments)
{
  const ConvexPolygon p({{0, 0}, {3, 0}, {0, 2}});
  const RigidTransform t{0.7, Vec2(3.0, -2.0)};
  const ConvexPolygon q = p.transformed(t);
  EXPECT_EQ(q.n_vertices(), p.n_vertices());
  EXPECT_NEAR(q.area(), p.area(), kRotated * p.area());
  expect_vec_near(q.centroid(), t.rotation() * p.centroid() + t.translation,
                  kRotated * p.length_scale());
  EXPECT_NEAR(q.polar_moment(), p.polar_moment(), kRotated * p.polar_moment());
  // The inertia tensor [[∫y², -∫xy], [-∫xy, ∫x²]] rotates as R J R^T.
  const Mat2 r = t.rotation();
  EXPECT_NEAR((q.second_moment() - r * p.second_moment() * r.transpose()).norm(), 0.0,
              kRotated * p.polar_moment());
  EXPECT_TRUE(test::strictly_convex_ccw(q.vertices()));
  for (std::size_t i = 0; i < p.n_vertices(); ++i)
    expect_vec_near(q.vertex(i), t.apply(p.vertex(i)), kRotated * p.length_scale());
}

TEST(ConvexPolygon, TranslationOnlyIsExactForSquare)
{
  const ConvexPolygon p = square(1.0);
  const ConvexPolygon q = p.transformed(RigidTransform{0.0, Vec2(2.0, 4.0)});
  EXPECT_NEAR(q.area(), 1.0, kExact);
  expect_vec_near(q.centroid(), Vec2(2.5, 4.5), kExact);
  expect_vec_near(q.bounding_box().lower, Vec2(2.0, 4.0), 0.0);
  expect_vec_near(q.bounding_box().upper, Vec2(3.0, 5.0), 0.0);
}

TEST(ConvexPolygon, Centred)
{
  const ConvexPolygon p({{1, 1}, {4, 1}, {1, 3}});
  const ConvexPolygon c = p.centred();
  expect_vec_near(c.centroid(), Vec2::Zero(), kExact);
  EXPECT_NEAR(c.area(), p.area(), kExact);
  EXPECT_NEAR((c.second_moment() - p.second_moment()).norm(), 0.0, kExact);
  for (std::size_t i = 0; i < p.n_vertices(); ++i)
    expect_vec_near(c.vertex(i), p.vertex(i) - p.centroid(), kExact);
}

TEST(ConvexPolygon, FarFromOriginKeepsArea)
{
  const Vec2 far(1e6, 1e6);
  const ConvexPolygon near_square = square(1.0);
  const ConvexPolygon far_square = square(1.0, far);
  EXPECT_NEAR(far_square.area(), near_square.area(), kFarFromOrigin * near_square.area());
  EXPECT_NEAR(far_square.polar_moment(), near_square.polar_moment(),
              kFarFromOrigin * near_square.polar_moment());
  expect_vec_near(far_square.centroid(), far + Vec2(0.5, 0.5), kFarFromOrigin * 1e6);

  // A general polygon given directly in far coordinates (validated constructor).
  const std::vector<Vec2> base = {{0, 0}, {1.3, 0.2}, {1.1, 0.9}, {0.3, 1.4}, {-0.4, 0.6}};
  std::vector<Vec2> moved;
  for (const Vec2& v : base)
    moved.push_back(v + far);
  const ConvexPolygon a(base), b(moved);
  EXPECT_EQ(b.n_vertices(), a.n_vertices());
  EXPECT_NEAR(b.area(), a.area(), kFarFromOrigin * a.area());
  EXPECT_NEAR(b.polar_moment(), a.polar_moment(), kFarFromOrigin * a.polar_moment());
}

// ---------------------------------------------------------------- errors

TEST(ConvexPolygonErrors, FewerThanThreeVertices)
{
  const std::string m = error_message([] { ConvexPolygon({{0, 0}, {1, 0}}); });
  EXPECT_TRUE(mentions(m, "at least 3 vertices")) << m;
  EXPECT_TRUE(mentions(m, "got 2")) << m;
  const std::string empty = error_message([] { ConvexPolygon(std::vector<Vec2>{}); });
  EXPECT_TRUE(mentions(empty, "at least 3 vertices")) << empty;
}

TEST(ConvexPolygonErrors, NonFiniteVertex)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::string m1 = error_message([&] { ConvexPolygon({{0, 0}, {1, nan}, {0, 1}}); });
  EXPECT_TRUE(mentions(m1, "not finite")) << m1;
  EXPECT_TRUE(mentions(m1, "vertex 1")) << m1;
  const std::string m2 = error_message([&] { ConvexPolygon({{0, 0}, {1, 0}, {-inf, 1}}); });
  EXPECT_TRUE(mentions(m2, "not finite")) << m2;
  EXPECT_TRUE(mentions(m2, "vertex 2")) << m2;
}

TEST(ConvexPolygonErrors, AllPointsCollinear)
{
  // Listed out of order along the line, so that the cleaning reduces them to 2 points.
  const std::string m = error_message([] { ConvexPolygon({{1, 1}, {2, 2}, {0, 0}}); });
  EXPECT_TRUE(mentions(m, "one line")) << m;
}

// The same collinear points, listed in order along the line. The problem is still that
// they are on one line, and the message should say so (whatever the order).
TEST(ConvexPolygonErrors, AllPointsCollinearInLineOrder)
{
  const std::string m = error_message([] { ConvexPolygon({{0, 0}, {1, 1}, {2, 2}, {3, 3}}); });
  EXPECT_TRUE(mentions(m, "one line")) << m;
}

TEST(ConvexPolygonErrors, ReflexVertex)
{
  // A dart: (1, 0.5) is a reflex vertex.
  const std::string m = error_message(
      [] {
        ConvexPolygon({{0, 0}, {2, 0}, {2, 2}, {1, 0.5}, {0, 2}});
      });
  EXPECT_TRUE(mentions(m, "not convex")) << m;
  EXPECT_TRUE(mentions(m, "(1, 0.5)")) << m;
}

TEST(ConvexPolygonErrors, SelfIntersectingPentagram)
{
  // The 5 points of a regular star, visited in star order (every second point).
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k)
  {
    const double angle = 0.5 * kPi + 2.0 * (2.0 * kPi / 5.0) * k;
    star.emplace_back(std::cos(angle), std::sin(angle));
  }
  const std::string m = error_message([&] { ConvexPolygon{star}; });
  EXPECT_TRUE(mentions(m, "intersects itself")) << m;
  // Clockwise star order too.
  std::vector<Vec2> reversed(star.rbegin(), star.rend());
  const std::string m2 = error_message([&] { ConvexPolygon{reversed}; });
  EXPECT_TRUE(mentions(m2, "intersects itself")) << m2;
}

// A bow-tie (figure eight): its shoelace area is exactly 0 because the two lobes cancel,
// but its points are not on one line; the message must name the real problem.
TEST(ConvexPolygonErrors, SelfIntersectingBowTie)
{
  const std::string m = error_message([] { ConvexPolygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}); });
  EXPECT_TRUE(mentions(m, "intersects itself") || mentions(m, "not convex")) << m;
  EXPECT_FALSE(mentions(m, "one line")) << m;
}

TEST(ConvexPolygonErrors, ZeroArea)
{
  // A triangle 1e-11 high and 1 long: area 5e-12, below kMinRelativeArea (1e-10) times the
  // squared diagonal, but its turns (|sin| ~ 2e-11) are not collinear.
  const std::string m = error_message([] { ConvexPolygon({{0, 0}, {1, 0}, {0.5, 1e-11}}); });
  EXPECT_TRUE(mentions(m, "no area")) << m;
}

TEST(ConvexPolygonErrors, AllVerticesCoincide)
{
  const std::string m = error_message([] { ConvexPolygon({{2, 3}, {2, 3}, {2, 3}, {2, 3}}); });
  EXPECT_TRUE(mentions(m, "coincide")) << m;
  EXPECT_TRUE(mentions(m, "(2, 3)")) << m;
}

TEST(ConvexPolygonErrors, MessageSaysWhereAndHowToFix)
{
  try
  {
    ConvexPolygon({{0, 0}, {1, 0}});
    FAIL() << "no error";
  }
  catch (const Error& e)
  {
    EXPECT_EQ(e.where(), "ConvexPolygon");
    EXPECT_FALSE(e.hint().empty());
    EXPECT_TRUE(mentions(e.hint(), "at least 3")) << e.hint();
  }
}

} // namespace
} // namespace rubble
