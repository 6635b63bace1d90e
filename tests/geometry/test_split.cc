// split(): exact pieces of squares and a hexagon, every non-split status, argument errors,
// and conservation over 10,000 random polygons cut by random lines through an interior
// point: area, first moment and second moment add up, pieces are convex, lie on their side
// of the line and share the cut edge.

#include "geometry_test_util.h"
#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/split.h"
#include "rubble/geometry/tolerances.h"
#include "rubble/random.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <string>
#include <vector>

namespace rubble
{
namespace
{
using test::error_message;
using test::kPi;
using test::mentions;

/// Absolute tolerance for the hand-worked cases: coordinates are small dyadic numbers, thirds
/// or sqrt(3)/2, so every quantity is exact or off by a few ulps of 1 (2.2e-16).
constexpr double kExact = 1e-14;

/// Relative tolerance on conservation (areas, moments) over the random cuts. Reason: the
/// header promises that the areas add up to 1e-12 relative; the pieces share their cut points
/// bit for bit, so the only error is the rounding of each piece's shoelace sums, bounded by
/// 6.6e-13 for test::random_polygon's shapes (see geometry_test_util.h).
constexpr double kConservation = 1e-12;

/// A piece vertex may sit this many kOnLineTolerance x L on the wrong side of the line: the
/// split classifies vertices within 1 band as on the line, and a computed crossing point is
/// off the line by a few ulps of L; 2 bands cover both.
constexpr double kSideBands = 2.0;

/// Number of random cuts (the brief asks for at least 10,000).
constexpr int kRandomCuts = 10000;

ConvexPolygon unit_square()
{
  return ConvexPolygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
}

void expect_vec_near(const Vec2& actual, const Vec2& expected, double tol)
{
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
}

/// Signed distance of `x` from the directed line a -> b, positive on the left.
double side(const Vec2& a, const Vec2& b, const Vec2& x)
{
  return cross(b - a, x - a) / (b - a).norm();
}

bool has_vertex(const ConvexPolygon& p, const Vec2& x, double tol)
{
  return std::any_of(p.vertices().begin(), p.vertices().end(),
                     [&](const Vec2& v) { return (v - x).norm() <= tol; });
}

/// The inertia tensor [[∫y², -∫xy], [-∫xy, ∫x²]] of `p` about the point `o` (parallel axes).
Mat2 inertia_about(const ConvexPolygon& p, const Vec2& o)
{
  const Vec2 d = p.centroid() - o;
  return p.second_moment() + p.area() * (d.squaredNorm() * Mat2::Identity() - d * d.transpose());
}

// ---------------------------------------------------------------- exact cases

TEST(Split, UnitSquareByVerticalLine)
{
  const ConvexPolygon sq = unit_square();
  // Upwards through x = 0.5: the left piece is x < 0.5.
  const SplitResult r = split(sq, {0.5, -1.0}, {0.5, 2.0});
  ASSERT_EQ(r.status, SplitStatus::split);
  ASSERT_TRUE(r.left && r.right);
  EXPECT_EQ(r.left->n_vertices(), 4u);
  EXPECT_EQ(r.right->n_vertices(), 4u);
  EXPECT_NEAR(r.left->area(), 0.5, kExact);
  EXPECT_NEAR(r.right->area(), 0.5, kExact);
  expect_vec_near(r.left->centroid(), Vec2(0.25, 0.5), kExact);
  expect_vec_near(r.right->centroid(), Vec2(0.75, 0.5), kExact);
  EXPECT_NEAR(r.smaller_area_fraction, 0.5, kExact);
  // Rectangle 0.5 x 1 about its centroid: Ixx = 0.5 x 1^3 / 12, Iyy = 1 x 0.5^3 / 12.
  EXPECT_NEAR(r.left->second_moment()(0, 0), 0.5 / 12.0, kExact);
  EXPECT_NEAR(r.left->second_moment()(1, 1), 0.125 / 12.0, kExact);
  EXPECT_NEAR(r.left->second_moment()(0, 1), 0.0, kExact);
  for (const Vec2& c : {Vec2(0, 0), Vec2(0.5, 0), Vec2(0.5, 1), Vec2(0, 1)})
    EXPECT_TRUE(has_vertex(*r.left, c, kExact)) << c.transpose();
  for (const Vec2& c : {Vec2(0.5, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0.5, 1)})
    EXPECT_TRUE(has_vertex(*r.right, c, kExact)) << c.transpose();

  // Downwards: left and right swap.
  const SplitResult d = split(sq, {0.5, 2.0}, {0.5, -1.0});
  ASSERT_EQ(d.status, SplitStatus::split);
  expect_vec_near(d.left->centroid(), Vec2(0.75, 0.5), kExact);
  expect_vec_near(d.right->centroid(), Vec2(0.25, 0.5), kExact);
}

TEST(Split, LineIsInfiniteNotASegment)
{
  // a and b both far below the square: the line x = 0.5 still cuts it.
  const SplitResult r = split(unit_square(), {0.5, -10.0}, {0.5, -9.0});
  ASSERT_EQ(r.status, SplitStatus::split);
  EXPECT_NEAR(r.left->area(), 0.5, kExact);
}

TEST(Split, UnitSquareByDiagonal)
{
  // Through two vertices, (0, 0) and (1, 1): two triangles.
  const SplitResult r = split(unit_square(), {0.0, 0.0}, {1.0, 1.0});
  ASSERT_EQ(r.status, SplitStatus::split);
  EXPECT_EQ(r.left->n_vertices(), 3u);
  EXPECT_EQ(r.right->n_vertices(), 3u);
  EXPECT_NEAR(r.left->area(), 0.5, kExact);
  EXPECT_NEAR(r.right->area(), 0.5, kExact);
  // Left of the direction (1, 1): the upper-left triangle (0,0), (1,1), (0,1).
  expect_vec_near(r.left->centroid(), Vec2(1.0 / 3.0, 2.0 / 3.0), kExact);
  expect_vec_near(r.right->centroid(), Vec2(2.0 / 3.0, 1.0 / 3.0), kExact);
  EXPECT_NEAR(r.smaller_area_fraction, 0.5, kExact);
}

TEST(Split, HexagonThroughOppositeVertices)
{
  std::vector<Vec2> hex;
  for (int k = 0; k < 6; ++k)
    hex.emplace_back(std::cos(k * kPi / 3.0), std::sin(k * kPi / 3.0));
  const ConvexPolygon p(hex);
  const SplitResult r = split(p, {-1.0, 0.0}, {1.0, 0.0});
  ASSERT_EQ(r.status, SplitStatus::split);
  // Each half is a trapezoid: bases 2 and 1, height sqrt(3)/2, area 3 sqrt(3)/4, centroid
  // height h (b1 + 2 b2) / (3 (b1 + b2)) = 2 sqrt(3) / 9 from the long base.
  const double half_area = 3.0 * std::sqrt(3.0) / 4.0;
  const double y = 2.0 * std::sqrt(3.0) / 9.0;
  EXPECT_EQ(r.left->n_vertices(), 4u);
  EXPECT_EQ(r.right->n_vertices(), 4u);
  EXPECT_NEAR(r.left->area(), half_area, kExact);
  EXPECT_NEAR(r.right->area(), half_area, kExact);
  // Direction +x: the left piece is the upper half.
  expect_vec_near(r.left->centroid(), Vec2(0.0, y), kExact);
  expect_vec_near(r.right->centroid(), Vec2(0.0, -y), kExact);
}

TEST(Split, ThroughOneVertexAndAnEdge)
{
  // From (0, 0) through (1, 0.5): triangle (0,0), (1,0), (1,0.5) on the right.
  const SplitResult r = split(unit_square(), {0.0, 0.0}, {1.0, 0.5});
  ASSERT_EQ(r.status, SplitStatus::split);
  EXPECT_EQ(r.right->n_vertices(), 3u);
  EXPECT_EQ(r.left->n_vertices(), 4u);
  EXPECT_NEAR(r.right->area(), 0.25, kExact);
  EXPECT_NEAR(r.left->area(), 0.75, kExact);
  expect_vec_near(r.right->centroid(), Vec2(2.0 / 3.0, 1.0 / 6.0), kExact);
  EXPECT_NEAR(r.smaller_area_fraction, 0.25, kExact);
}

// ---------------------------------------------------------------- other statuses

TEST(Split, LineMissesPolygon)
{
  for (const auto& [a, b] : std::vector<std::pair<Vec2, Vec2>>{
           {{0, 2}, {1, 2}}, {{-0.5, 0}, {-0.5, 1}}, {{3, 0}, {0, 3}}})
  {
    const SplitResult r = split(unit_square(), a, b);
    EXPECT_EQ(r.status, SplitStatus::misses) << to_string(r.status);
    EXPECT_FALSE(r.left.has_value());
    EXPECT_FALSE(r.right.has_value());
    EXPECT_EQ(r.smaller_area_fraction, 0.0);
  }
}

TEST(Split, LineGrazesPolygon)
{
  const std::vector<std::pair<Vec2, Vec2>> lines = {
      {{0, 0}, {1, 0}},  // along the bottom edge
      {{5, 1}, {7, 1}},  // along the top edge (the line, not the segment)
      {{1, 0}, {1, 1}},  // along the right edge, upwards
      {{0, 1}, {0, 0}},  // along the left edge, downwards
      {{0, 0}, {1, -1}}, // through the vertex (0, 0) only
      {{2, 0}, {0, 2}},  // through the vertex (1, 1) only
  };
  for (const auto& [a, b] : lines)
  {
    const SplitResult r = split(unit_square(), a, b);
    EXPECT_EQ(r.status, SplitStatus::grazes)
        << to_string(r.status) << " for " << a.transpose() << " -> " << b.transpose();
    EXPECT_FALSE(r.left.has_value());
    EXPECT_FALSE(r.right.has_value());
    EXPECT_EQ(r.smaller_area_fraction, 0.0);
  }
}

TEST(Split, SliverNearAVertexIsRejected)
{
  // x + y = 0.01 cuts off the corner triangle of area 0.01^2 / 2 = 5e-5 < 0.01.
  const SplitResult r = split(unit_square(), {0.01, 0.0}, {0.0, 0.01}, 0.01);
  EXPECT_EQ(r.status, SplitStatus::sliver_rejected) << to_string(r.status);
  EXPECT_FALSE(r.left.has_value());
  EXPECT_FALSE(r.right.has_value());
  EXPECT_NEAR(r.smaller_area_fraction, 5e-5, 5e-5 * kConservation);

  // The same cut without a minimum fraction is made.
  const SplitResult ok = split(unit_square(), {0.01, 0.0}, {0.0, 0.01}, 0.0);
  ASSERT_EQ(ok.status, SplitStatus::split) << to_string(ok.status);
  EXPECT_NEAR(std::min(ok.left->area(), ok.right->area()), 5e-5, 5e-5 * kConservation);
  EXPECT_NEAR(ok.left->area() + ok.right->area(), 1.0, kConservation);

  // A smaller piece above the requested fraction is made.
  const SplitResult big = split(unit_square(), {0.3, 0.0}, {0.3, 1.0}, 0.29);
  EXPECT_EQ(big.status, SplitStatus::split);
  EXPECT_NEAR(big.smaller_area_fraction, 0.3, kExact);
}

TEST(Split, ToString)
{
  EXPECT_STREQ(to_string(SplitStatus::split), "split");
  EXPECT_STREQ(to_string(SplitStatus::misses), "misses");
  EXPECT_STREQ(to_string(SplitStatus::grazes), "grazes");
  EXPECT_STREQ(to_string(SplitStatus::sliver_rejected), "sliver_rejected");
}

// ---------------------------------------------------------------- errors

TEST(SplitErrors, InvalidMinAreaFraction)
{
  const ConvexPolygon sq = unit_square();
  for (double f : {-0.1, 0.5, 0.7, std::numeric_limits<double>::quiet_NaN()})
  {
    const std::string m = error_message([&] { split(sq, {0.5, 0}, {0.5, 1}, f); });
    EXPECT_TRUE(mentions(m, "minimum area fraction")) << m;
    EXPECT_TRUE(mentions(m, "[0, 0.5)")) << m;
  }
}

TEST(SplitErrors, CoincidentOrNonFinitePoints)
{
  const ConvexPolygon sq = unit_square();
  const std::string m = error_message([&] { split(sq, {0.5, 0.5}, {0.5, 0.5}); });
  EXPECT_TRUE(mentions(m, "two distinct")) << m;
  const double inf = std::numeric_limits<double>::infinity();
  const std::string m2 = error_message([&] { split(sq, {0.5, 0.5}, {inf, 0.5}); });
  EXPECT_TRUE(mentions(m2, "finite")) << m2;
}

// ---------------------------------------------------------------- random conservation

TEST(SplitProperties, RandomCutsConserveAndStayOnTheirSide)
{
  Random random(31415);
  for (int k = 0; k < kRandomCuts; ++k)
  {
    const ConvexPolygon p =
        test::random_polygon(random, Vec2(random.uniform(-5, 5), random.uniform(-5, 5)));
    const Vec2 c = test::random_interior_point(random, p);
    const double phi = random.uniform(0.0, 2.0 * kPi);
    const Vec2 dir(std::cos(phi), std::sin(phi));
    // a and b anywhere on the line through c (the line is what matters, not the segment).
    const Vec2 a = c + random.uniform(-2.0, 2.0) * dir;
    const Vec2 b = a + random.uniform(0.01, 3.0) * dir;

    const SplitResult r = split(p, a, b);
    // A line through a point bounded away from the boundary always makes two pieces.
    ASSERT_EQ(r.status, SplitStatus::split) << "cut " << k << ": " << to_string(r.status);
    const ConvexPolygon &l = *r.left, &rt = *r.right;
    const double L = p.length_scale();

    // Area, first moment and second moment (about the parent's centroid) add up.
    ASSERT_NEAR(l.area() + rt.area(), p.area(), kConservation * p.area()) << "cut " << k;
    const Vec2 moment = l.area() * l.centroid() + rt.area() * rt.centroid();
    ASSERT_NEAR((moment - p.area() * p.centroid()).norm(), 0.0, kConservation * p.area() * L)
        << "cut " << k;
    const Mat2 inertia = inertia_about(l, p.centroid()) + inertia_about(rt, p.centroid());
    ASSERT_NEAR((inertia - p.second_moment()).norm(), 0.0, kConservation * p.polar_moment())
        << "cut " << k;
    ASSERT_NEAR(r.smaller_area_fraction, std::min(l.area(), rt.area()) / p.area(), kConservation)
        << "cut " << k;

    // Convex, on their side of the line, inside the parent.
    ASSERT_TRUE(test::strictly_convex_ccw(l.vertices())) << "cut " << k;
    ASSERT_TRUE(test::strictly_convex_ccw(rt.vertices())) << "cut " << k;
    const double band = kSideBands * geometry::kOnLineTolerance * L;
    std::vector<Vec2> cut_l, cut_r;
    for (const Vec2& v : l.vertices())
    {
      ASSERT_GE(side(a, b, v), -band) << "cut " << k;
      ASSERT_TRUE(p.contains(v)) << "cut " << k;
      if (std::abs(side(a, b, v)) <= band)
        cut_l.push_back(v);
    }
    for (const Vec2& v : rt.vertices())
    {
      ASSERT_LE(side(a, b, v), band) << "cut " << k;
      ASSERT_TRUE(p.contains(v)) << "cut " << k;
      if (std::abs(side(a, b, v)) <= band)
        cut_r.push_back(v);
    }
    // The pieces share the cut edge: the same two end points, bit for bit.
    ASSERT_EQ(cut_l.size(), 2u) << "cut " << k;
    ASSERT_EQ(cut_r.size(), 2u) << "cut " << k;
    ASSERT_TRUE((cut_l[0] == cut_r[0] && cut_l[1] == cut_r[1]) ||
                (cut_l[0] == cut_r[1] && cut_l[1] == cut_r[0]))
        << "cut " << k;
  }
}

// Splitting is independent of how the line is given: reversing a -> b swaps the pieces,
// and any two other points on the same line give the same pieces.
TEST(SplitProperties, SameLineGivenDifferently)
{
  Random random(2718);
  for (int k = 0; k < 1000; ++k)
  {
    const ConvexPolygon p = test::random_polygon(random);
    const Vec2 c = test::random_interior_point(random, p);
    const double phi = random.uniform(0.0, 2.0 * kPi);
    const Vec2 dir(std::cos(phi), std::sin(phi));
    const SplitResult fwd = split(p, c, c + dir);
    const SplitResult rev = split(p, c + dir, c);
    ASSERT_EQ(fwd.status, SplitStatus::split);
    ASSERT_EQ(rev.status, SplitStatus::split);
    ASSERT_NEAR(fwd.left->area(), rev.right->area(), kConservation * p.area()) << "cut " << k;
    ASSERT_NEAR(fwd.right->area(), rev.left->area(), kConservation * p.area()) << "cut " << k;
    ASSERT_NEAR((fwd.left->centroid() - rev.right->centroid()).norm(), 0.0,
                kConservation * p.length_scale())
        << "cut " << k;
  }
}

} // namespace
} // namespace rubble
