// The structured quadrilateral mesh covers the polygon exactly with convex cells, for
// regular, elongated, slender and triangular shapes, at about the requested cell count.
#include "fem/fem_test_util.h"
#include "rubble/fem/structured_mesh.h"

#include <cmath>
#include <gtest/gtest.h>

namespace rubble::fem
{
namespace
{
/// Relative tolerance on the mesh area: straight cells between nodes on the polygon edges
/// cover it exactly, up to the rounding of ~100 shoelace sums (1e-14 relative).
constexpr double kAreaTolerance = 1e-12;

using rubble::testing::regular;

double mesh_area(const QuadMesh& m)
{
  double a = 0.0;
  for (const auto& c : m.cells)
    a += 0.5 * cross(m.nodes[c[3]] - m.nodes[c[0]], m.nodes[c[2]] - m.nodes[c[1]]);
  return a;
}

void expect_valid(const ConvexPolygon& p, int target)
{
  const QuadMesh m = make_structured_quad_mesh(p, target);
  EXPECT_NEAR(mesh_area(m), p.area(), kAreaTolerance * p.area());
  EXPECT_GE(min_corner_quality(m), -1e-9);
  for (const Vec2& v : p.vertices())
  {
    double nearest = 1e300;
    for (const Vec2& x : m.nodes)
      nearest = std::min(nearest, (x - v).norm());
    EXPECT_LT(nearest, 1e-12 * p.length_scale()) << "polygon vertex is not a mesh node";
  }
}

TEST(StructuredMesh, TwentyGonHas121CellsAtDefault)
{
  const ConvexPolygon disk = regular(20, 0.05);
  const QuadMesh m = make_structured_quad_mesh(disk, 120);
  EXPECT_EQ(m.n_s, 11);
  EXPECT_EQ(m.n_t, 11);
  EXPECT_GT(min_corner_quality(m), 0.0);
  expect_valid(disk, 120);
}

TEST(StructuredMesh, ManyShapesAreValid)
{
  expect_valid(regular(3, 1.0), 120);
  expect_valid(regular(5, 1.0), 120);
  expect_valid(regular(7, 0.02), 50);
  expect_valid(regular(40, 1.0), 120);
  expect_valid(ConvexPolygon({{0, 0}, {1, 0}, {1, 0.01}, {0, 0.01}}), 120); // 100:1
  expect_valid(ConvexPolygon({{0, 0}, {1, 0}, {0.5, 0.02}}), 120);          // sliver
  expect_valid(ConvexPolygon({{0, 0}, {3, 0}, {3.2, 0.4}, {2, 1}, {-0.3, 0.6}}), 30);
}

TEST(StructuredMesh, CellCountFollowsTarget)
{
  for (int target : {20, 60, 120, 300})
  {
    const QuadMesh m = make_structured_quad_mesh(regular(6, 1.0), target);
    EXPECT_NEAR(static_cast<double>(m.cells.size()), target, 0.25 * target);
  }
}

TEST(StructuredMesh, AnUlpOfTheVerticesDoesNotChangeTheMesh)
{
  // On a regular polygon many corner sets score the same in exact arithmetic; the rounding
  // of the vertices must not decide between them (numpy's and libm's cos/sin, an ulp apart,
  // once gave two meshes of the Brazilian disk). Each vertex moved by a few ulps gives the
  // same mesh: the same cells, and every node where it was, up to that rounding.
  constexpr double kNodeTolerance = 1e-12; // relative to the size; ulps are 1e-16
  for (int n : {8, 12, 20, 40})
  {
    const ConvexPolygon exact = regular(n, 0.05);
    std::vector<Vec2> moved = exact.vertices();
    for (std::size_t i = 0; i < moved.size(); ++i)
    {
      const double up = i % 3 == 0 ? 1.0 : -1.0;
      for (int k = 0; k < 1 + static_cast<int>(i % 4); ++k)
      {
        moved[i].x() = std::nextafter(moved[i].x(), up * 1.0);
        moved[i].y() = std::nextafter(moved[i].y(), -up * 1.0);
      }
    }
    for (bool triangles : {false, true})
    {
      const CellMesh a = make_structured_mesh(exact, 120, triangles);
      const CellMesh b = make_structured_mesh(ConvexPolygon(moved), 120, triangles);
      ASSERT_EQ(a.cells, b.cells) << n << "-gon, triangles " << triangles;
      ASSERT_EQ(a.nodes.size(), b.nodes.size());
      double worst = 0.0;
      for (std::size_t i = 0; i < a.nodes.size(); ++i)
        worst = std::max(worst, (a.nodes[i] - b.nodes[i]).norm());
      EXPECT_LT(worst, kNodeTolerance * exact.length_scale()) << n << "-gon";
    }
  }
}

} // namespace
} // namespace rubble::fem
