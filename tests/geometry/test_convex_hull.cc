// convex_hull: the output is the hull (every point inside or on it, strictly convex,
// counter-clockwise from the lowest point), and the large-input shortcut (dropping the points
// deep inside first) gives the same hull, to the bit, as the plain monotone chain.

#include "rubble/geometry/convex_hull.h"
#include "rubble/random.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

namespace rubble
{
namespace
{
constexpr double kPi = 3.14159265358979323846;

/// Points at most this fraction of the extent squared outside a hull edge count as on it.
/// Reason: a cross product of coordinates of order 1 is rounded by ~1e-16; the points here
/// are at least 1e-6 of the extent apart, so a missed hull vertex is outside by far more.
constexpr double kOnEdge = 1e-12;

/// Checks that `hull` is the convex hull of `p`: strictly convex and counter-clockwise, from
/// the lowest (then leftmost) point, with every point inside or on it.
void expect_is_hull(const std::vector<Vec2>& p, const std::vector<std::size_t>& hull)
{
  ASSERT_GE(hull.size(), 3u);
  double extent = 0.0;
  for (const Vec2& q : p)
    extent = std::max(extent, (q - p[hull[0]]).norm());
  const std::size_t m = hull.size();
  for (std::size_t k = 0; k < m; ++k)
  {
    const Vec2& a = p[hull[k]];
    const Vec2& b = p[hull[(k + 1) % m]];
    const Vec2& c = p[hull[(k + 2) % m]];
    EXPECT_GT(cross(b - a, c - b), 0.0) << "hull vertex " << (k + 1) % m << " is not convex";
    const Vec2 e = (b - a) / (b - a).norm();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (cross(e, p[i] - a) < -kOnEdge * extent)
      {
        ADD_FAILURE() << "point " << i << " is outside hull edge " << k;
        return;
      }
  }
  for (std::size_t i : hull)
    EXPECT_TRUE(p[i].y() > p[hull[0]].y() ||
                (p[i].y() == p[hull[0]].y() && p[i].x() >= p[hull[0]].x()));
}

/// The vertices of ~1000 random 5-9-gons packed in a disk, as the rubber ring sees a sample.
std::vector<Vec2> grain_vertices(Random& random, int n_grains)
{
  std::vector<Vec2> p;
  for (int g = 0; g < n_grains; ++g)
  {
    const double r = std::sqrt(random.uniform()), t = random.uniform(0.0, 2.0 * kPi);
    const Vec2 c(r * std::cos(t), r * std::sin(t));
    const int n = random.integer(5, 9);
    const double phase = random.uniform(0.0, 2.0 * kPi);
    for (int v = 0; v < n; ++v)
    {
      const double a = phase + 2.0 * kPi * v / n;
      p.push_back(c + 0.02 * Vec2(std::cos(a), 1.4 * std::sin(a)));
    }
  }
  return p;
}

TEST(ConvexHull, OfAGrainSampleEveryVertexIsInsideOrOnIt)
{
  Random random(7);
  for (int n : {10, 200, 1200, 5000})
  {
    const std::vector<Vec2> p = grain_vertices(random, n);
    std::vector<std::size_t> hull, order;
    convex_hull(p, hull, order);
    SCOPED_TRACE(n);
    expect_is_hull(p, hull);
  }
}

TEST(ConvexHull, PointsAddedInsideDoNotChangeItToTheBit)
{
  // 40 points on a wavy closed curve: below the shortcut's size, so the plain monotone chain.
  // Then the same with thousands of points inside (the shortcut drops most of them), with
  // the outer points at the end and at the start of the list.
  Random random(11);
  std::vector<Vec2> outer;
  for (int k = 0; k < 40; ++k)
  {
    const double a = 2.0 * kPi * (k + random.uniform(0.0, 0.5)) / 40.0;
    const double r = 1.0 + 0.05 * random.uniform();
    outer.emplace_back(3.0 + r * std::cos(a), -2.0 + 0.7 * r * std::sin(a));
  }
  std::vector<std::size_t> hull, order;
  convex_hull(outer, hull, order);
  std::vector<Vec2> expected;
  for (std::size_t i : hull)
    expected.push_back(outer[i]);

  for (bool outer_first : {false, true})
  {
    std::vector<Vec2> p;
    if (outer_first)
      p = outer;
    for (int k = 0; k < 6000; ++k)
    {
      // Inside the polygon of the outer points: a point between the centre and one of them.
      const Vec2 o = outer[static_cast<std::size_t>(random.integer(0, 39))];
      const double s = 0.999 * random.uniform();
      p.push_back(Vec2(3.0, -2.0) + s * (o - Vec2(3.0, -2.0)));
    }
    if (!outer_first)
      p.insert(p.end(), outer.begin(), outer.end());
    convex_hull(p, hull, order);
    std::vector<Vec2> got;
    for (std::size_t i : hull)
      got.push_back(p[i]);
    EXPECT_EQ(got, expected) << (outer_first ? "outer points first" : "outer points last");
  }
}

TEST(ConvexHull, PointsOnACircleAndOnTheEdgesOfASquare)
{
  // Every point of a circle is a hull vertex (none is inside the octagon of the shortcut);
  // a grid's hull is its four corners (the points on its edges are collinear, left out).
  std::vector<Vec2> circle;
  for (int k = 0; k < 1000; ++k)
    circle.emplace_back(std::cos(2.0 * kPi * k / 1000.0), std::sin(2.0 * kPi * k / 1000.0));
  std::vector<std::size_t> hull, order;
  convex_hull(circle, hull, order);
  EXPECT_EQ(hull.size(), circle.size());
  expect_is_hull(circle, hull);

  std::vector<Vec2> grid;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 30; ++j)
      grid.emplace_back(i, j);
  convex_hull(grid, hull, order);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_EQ(grid[hull[0]], Vec2(0, 0));
  EXPECT_EQ(grid[hull[1]], Vec2(30, 0));
  EXPECT_EQ(grid[hull[2]], Vec2(30, 30));
  EXPECT_EQ(grid[hull[3]], Vec2(0, 30));
}

} // namespace
} // namespace rubble
