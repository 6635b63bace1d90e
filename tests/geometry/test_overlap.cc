// intersect(): exact overlaps worked out by hand, every degenerate case of the header
// (touching, collinear edges, identical, nested, apart), and properties over 10,000 random
// pairs: bounded by the smaller area, symmetric, invariant under rigid motions, centroid
// inside both, chord on both boundaries, and the allocation-free form equal to the plain one.

#include "geometry_test_util.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/overlap.h"
#include "rubble/geometry/tolerances.h"
#include "rubble/random.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <utility>
#include <vector>

namespace rubble
{
namespace
{
using test::boundary_distance;
using test::kPi;

/// Absolute tolerance for the hand-worked cases: all coordinates are small dyadic numbers or
/// thirds, so clipping and shoelace sums are exact or off by a few ulps of 1 (2.2e-16).
constexpr double kExact = 1e-14;

/// Relative (to the smaller polygon's area) tolerance for areas in the random tests: the
/// rounding bound of test::random_polygon's limits (6.6e-13, see geometry_test_util.h), which
/// is also the contract's invariance budget (1e-12).
constexpr double kAreaRelative = 1e-12;

/// Points within this many kOnLineTolerance of a boundary count as on it: the library itself
/// accepts overlap vertices within 4 kOnLineTolerance x L of both boundaries as crossing
/// points; one more for the rounding of our own distance computation.
constexpr double kOnBoundaryBands = 5.0;

/// Number of random pairs for each property test (the brief asks for at least 10,000).
constexpr int kRandomPairs = 10000;

ConvexPolygon box(double x0, double y0, double x1, double y1)
{
  return ConvexPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

void expect_vec_near(const Vec2& actual, const Vec2& expected, double tol)
{
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
}

/// True if {a, b} == {x, y} as unordered pairs, within `tol`.
bool same_pair(const Vec2& a, const Vec2& b, const Vec2& x, const Vec2& y, double tol)
{
  return ((a - x).norm() <= tol && (b - y).norm() <= tol) ||
         ((a - y).norm() <= tol && (b - x).norm() <= tol);
}

bool finite(const Vec2& v)
{
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

void expect_all_finite(const Overlap& o)
{
  EXPECT_TRUE(std::isfinite(o.area));
  EXPECT_TRUE(finite(o.centroid)) << o.centroid.transpose();
  EXPECT_TRUE(finite(o.chord_a)) << o.chord_a.transpose();
  EXPECT_TRUE(finite(o.chord_b)) << o.chord_b.transpose();
  EXPECT_TRUE(std::isfinite(o.chord_length()));
  for (const Vec2& v : o.polygon)
    EXPECT_TRUE(finite(v)) << v.transpose();
}

/// Largest bounding-box diagonal of the pair (the library's length scale for the pair).
double pair_scale(const ConvexPolygon& p, const ConvexPolygon& q)
{
  return std::max(p.length_scale(), q.length_scale());
}

struct Pair
{
  ConvexPolygon p, q;
};

/// A random pair whose centroids are a uniform fraction of (rP + rQ) apart (circumradii):
/// most pairs overlap partially, some are nested, some apart.
Pair random_pair(Random& random)
{
  const Vec2 at(random.uniform(-5.0, 5.0), random.uniform(-5.0, 5.0));
  ConvexPolygon p = test::random_polygon(random, at);
  ConvexPolygon q0 = test::random_polygon(random, Vec2::Zero());
  const double reach = p.circumradius() + q0.circumradius();
  const double r = random.uniform(0.0, reach);
  const double phi = random.uniform(0.0, 2.0 * kPi);
  ConvexPolygon q =
      q0.transformed(RigidTransform{0.0, at + r * Vec2(std::cos(phi), std::sin(phi))});
  return Pair{std::move(p), std::move(q)};
}

/// Centroid tolerance for an overlap of area `area`: a centroid is a moment over an area,
/// so an area-like rounding of kAreaRelative x min area at lever arm L moves it by about
/// kAreaRelative x min area x L / area.
double centroid_tolerance(const ConvexPolygon& p, const ConvexPolygon& q, double area)
{
  return kAreaRelative * std::min(p.area(), q.area()) * pair_scale(p, q) / area;
}

// ---------------------------------------------------------------- exact cases

TEST(Overlap, OffsetUnitSquares)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(0.5, 0.25, 1.5, 1.25);
  for (const Overlap& o : {intersect(p, q), intersect(q, p)})
  {
    // Overlap [0.5, 1] x [0.25, 1].
    EXPECT_NEAR(o.area, 0.5 * 0.75, kExact);
    expect_vec_near(o.centroid, Vec2(0.75, 0.625), kExact);
    EXPECT_TRUE(o.overlapping());
    EXPECT_EQ(o.polygon.size(), 4u);
    EXPECT_NEAR(test::shoelace_area(o.polygon), 0.5 * 0.75, kExact);
    // The boundaries cross where P's right edge meets Q's bottom edge and where Q's left
    // edge meets P's top edge.
    ASSERT_TRUE(o.has_chord);
    EXPECT_TRUE(same_pair(o.chord_a, o.chord_b, Vec2(1.0, 0.25), Vec2(0.5, 1.0), kExact))
        << o.chord_a.transpose() << " / " << o.chord_b.transpose();
    EXPECT_NEAR(o.chord_length(), std::hypot(0.5, 0.75), kExact);
  }
}

TEST(Overlap, SquareAndTriangleCorner)
{
  // Triangle x >= 0.5, y >= 0.5, x + y <= 2.5 covers the square's corner [0.5, 1]^2.
  const ConvexPolygon p = box(0, 0, 1, 1);
  const ConvexPolygon t({{0.5, 0.5}, {2.0, 0.5}, {0.5, 2.0}});
  for (const Overlap& o : {intersect(p, t), intersect(t, p)})
  {
    EXPECT_NEAR(o.area, 0.25, kExact);
    expect_vec_near(o.centroid, Vec2(0.75, 0.75), kExact);
    ASSERT_TRUE(o.has_chord);
    EXPECT_TRUE(same_pair(o.chord_a, o.chord_b, Vec2(1.0, 0.5), Vec2(0.5, 1.0), kExact));
  }
}

TEST(Overlap, TriangleCutsSquareCorner)
{
  // Triangle x >= -1, y >= -1, x + y <= 1.5: the overlap is the unit square without the
  // corner triangle (1, 0.5), (1, 1), (0.5, 1) of area 1/8 and centroid (5/6, 5/6).
  // Area 7/8; centroid (1 x 1/2 - 1/8 x 5/6) / (7/8) = 19/42 in x and y.
  const ConvexPolygon p = box(0, 0, 1, 1);
  const ConvexPolygon t({{-1, -1}, {2.5, -1}, {-1, 2.5}});
  for (const Overlap& o : {intersect(p, t), intersect(t, p)})
  {
    EXPECT_NEAR(o.area, 7.0 / 8.0, kExact);
    expect_vec_near(o.centroid, Vec2(19.0 / 42.0, 19.0 / 42.0), kExact);
    EXPECT_EQ(o.polygon.size(), 5u);
    ASSERT_TRUE(o.has_chord);
    EXPECT_TRUE(same_pair(o.chord_a, o.chord_b, Vec2(1.0, 0.5), Vec2(0.5, 1.0), kExact));
  }
}

TEST(Overlap, VertexOnVertexTouching)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(1, 1, 2, 2);
  for (const Overlap& o : {intersect(p, q), intersect(q, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_FALSE(o.overlapping());
    EXPECT_TRUE(o.polygon.empty());
    EXPECT_FALSE(o.has_chord);
    EXPECT_EQ(o.chord_length(), 0.0);
    // The would-be contact point is the touching vertex.
    expect_vec_near(o.centroid, Vec2(1.0, 1.0), kExact);
  }
}

TEST(Overlap, VertexOnEdgeTouching)
{
  // A diamond whose left vertex (1, 0.5) touches the square's right edge.
  const ConvexPolygon p = box(0, 0, 1, 1);
  const ConvexPolygon d({{1, 0.5}, {1.5, 0}, {2, 0.5}, {1.5, 1}});
  for (const Overlap& o : {intersect(p, d), intersect(d, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_TRUE(o.polygon.empty());
    EXPECT_FALSE(o.has_chord);
    expect_vec_near(o.centroid, Vec2(1.0, 0.5), kExact);
  }
}

TEST(Overlap, EdgeOnEdgeTouching)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(1, 0, 2, 1);
  for (const Overlap& o : {intersect(p, q), intersect(q, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_TRUE(o.polygon.empty());
    EXPECT_FALSE(o.has_chord);
    // On the shared edge x = 1, 0 <= y <= 1.
    EXPECT_NEAR(o.centroid.x(), 1.0, kExact);
    EXPECT_GE(o.centroid.y(), 0.0 - kExact);
    EXPECT_LE(o.centroid.y(), 1.0 + kExact);
  }
  // Sharing only part of an edge: the contact point is on the shared segment y in [0.5, 1].
  const ConvexPolygon r = box(1, 0.5, 2, 1.5);
  for (const Overlap& o : {intersect(p, r), intersect(r, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_NEAR(o.centroid.x(), 1.0, kExact);
    EXPECT_GE(o.centroid.y(), 0.5 - kExact);
    EXPECT_LE(o.centroid.y(), 1.0 + kExact);
  }
}

TEST(Overlap, CollinearOverlappingEdges)
{
  // Overlap [1, 2] x [0, 1]. Its bottom and top edges lie on both boundaries (shared); its
  // right edge is on P only and its left edge on Q only. The crossings are therefore at the
  // middles of the two shared stretches, (1.5, 0) and (1.5, 1), in either argument order:
  // the chord is vertical and the contact normal horizontal, as it must be.
  const ConvexPolygon p = box(0, 0, 2, 1), q = box(1, 0, 3, 1);
  const Overlap pq = intersect(p, q), qp = intersect(q, p);
  for (const Overlap& o : {pq, qp})
  {
    expect_all_finite(o);
    EXPECT_NEAR(o.area, 1.0, kExact);
    expect_vec_near(o.centroid, Vec2(1.5, 0.5), kExact);
    EXPECT_EQ(o.polygon.size(), 4u);
    ASSERT_TRUE(o.has_chord);
    EXPECT_NEAR(o.chord_length(), 1.0, kExact);
    EXPECT_TRUE(same_pair(o.chord_a, o.chord_b, Vec2(1.5, 0), Vec2(1.5, 1), kExact))
        << o.chord_a.transpose() << " / " << o.chord_b.transpose();
  }
}

TEST(Overlap, InnerPolygonSharingAnEdgeWithItsContainerHasNoChord)
{
  // The overlap is the inner box; its bottom edge is shared, the rest is its own: no
  // boundary crosses the other, whichever polygon comes first.
  const ConvexPolygon outer = box(0, 0, 4, 4), inner = box(1, 0, 2, 1);
  for (const Overlap& o : {intersect(outer, inner), intersect(inner, outer)})
  {
    expect_all_finite(o);
    EXPECT_NEAR(o.area, 1.0, kExact);
    EXPECT_FALSE(o.has_chord);
  }
}

TEST(Overlap, IdenticalPolygons)
{
  Random random(11);
  std::vector<ConvexPolygon> shapes = {box(0, 0, 1, 1), ConvexPolygon({{0, 0}, {3, 0}, {0, 2}})};
  for (int k = 0; k < 20; ++k)
    shapes.push_back(
        test::random_polygon(random, Vec2(random.uniform(-3, 3), random.uniform(-3, 3))));
  for (const ConvexPolygon& p : shapes)
  {
    const Overlap o = intersect(p, p);
    expect_all_finite(o);
    EXPECT_NEAR(o.area, p.area(), kAreaRelative * p.area());
    expect_vec_near(o.centroid, p.centroid(), kAreaRelative * p.length_scale());
    // No boundary crosses the other: no chord (the header's identical-polygons case).
    EXPECT_FALSE(o.has_chord);
    EXPECT_EQ(o.chord_length(), 0.0);
  }
}

TEST(Overlap, OneInsideTheOther)
{
  const ConvexPolygon outer = box(0, 0, 4, 4), inner = box(1, 1, 2, 2);
  for (const Overlap& o : {intersect(outer, inner), intersect(inner, outer)})
  {
    EXPECT_NEAR(o.area, 1.0, kExact);
    expect_vec_near(o.centroid, Vec2(1.5, 1.5), kExact);
    EXPECT_EQ(o.polygon.size(), 4u);
    EXPECT_FALSE(o.has_chord);
    EXPECT_EQ(o.chord_length(), 0.0);
  }
}

TEST(Overlap, Apart)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(3, 3, 4, 4);
  for (const Overlap& o : {intersect(p, q), intersect(q, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_TRUE(o.polygon.empty());
    EXPECT_FALSE(o.has_chord);
    // No touching point: the midpoint of the two centroids.
    expect_vec_near(o.centroid, Vec2(2.0, 2.0), kExact);
  }
}

TEST(Overlap, ApartWithOverlappingBoundingBoxes)
{
  // Boxes [0, 1]^2 and [0.6, 1]^2 overlap, but x + y <= 1 and x + y >= 1.6 do not.
  const ConvexPolygon p({{0, 0}, {1, 0}, {0, 1}});
  const ConvexPolygon q({{1, 1}, {0.6, 1}, {1, 0.6}});
  for (const Overlap& o : {intersect(p, q), intersect(q, p)})
  {
    expect_all_finite(o);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_TRUE(o.polygon.empty());
    EXPECT_FALSE(o.has_chord);
    expect_vec_near(o.centroid, 0.5 * (p.centroid() + q.centroid()), kExact);
  }
}

// P's top edge runs nearly parallel to Q's top edge y = 0, just above it: its right end is
// inside the clip band (0.999 of it) and its left end just outside (1.001 of it). The exact
// overlap is P minus a sliver of area ~ band x 1; whatever the band does, every overlap
// vertex must lie in both polygons (to the band) and the area must be P's to the band.
TEST(Overlap, NearlyParallelEdgesAtTheClipBand)
{
  const ConvexPolygon q = box(-1, -1, 1, 0);
  const ConvexPolygon shape({{0, -0.5}, {0.5, 0}, {-0.5, 0}});
  const double scale = pair_scale(q, shape); // q's diagonal, sqrt(5): the larger of the two
  const double band = geometry::kOnLineTolerance * scale;
  const ConvexPolygon p({{0, -0.5}, {0.5, 0.999 * band}, {-0.5, 1.001 * band}});
  const Overlap o = intersect(p, q);
  expect_all_finite(o);
  // Area of P above y = 0 is below 1.001 band x 1 (edge length 1); the band may count it in
  // or out, so the overlap is P's area to within 2 bands (times length 1).
  constexpr double kSliverBands = 2.0;
  EXPECT_NEAR(o.area, p.area(), kSliverBands * band)
      << "relative error " << (o.area - p.area()) / p.area();
  for (const Vec2& v : o.polygon)
  {
    EXPECT_GE(boundary_distance(p, v), -kOnBoundaryBands * band) << v.transpose();
    EXPECT_GE(boundary_distance(q, v), -kOnBoundaryBands * band) << v.transpose();
  }
}

// ---------------------------------------------------------------- separating edges

TEST(EdgeGap, SquaresApartAlongX)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(1.5, 0, 2.5, 1);
  // p's edge 1 runs from (1, 0) to (1, 1); q's edge 3 from (1.5, 1) to (1.5, 0).
  EXPECT_NEAR(edge_gap(view(p), view(q), 1), 0.5, kExact);
  EXPECT_NEAR(edge_gap(view(p), view(q), 4 + 3), 0.5, kExact);
  // p's other edges have q's vertices on their inner side: negative gaps.
  EXPECT_NEAR(edge_gap(view(p), view(q), 0), -1.0, kExact);
  EXPECT_NEAR(edge_gap(view(p), view(q), 3), -2.5, kExact);
  const EdgeGap w = widest_edge_gap(view(p), view(q));
  EXPECT_NEAR(w.gap, 0.5, kExact);
  EXPECT_TRUE(w.edge == 1 || w.edge == 7) << w.edge;
}

TEST(EdgeGap, TrianglesWithOverlappingBoundingBoxes)
{
  // x + y <= 1 and x + y >= 1.6: the hypotenuses are 0.6 / sqrt(2) apart.
  const ConvexPolygon p({{0, 0}, {1, 0}, {0, 1}});
  const ConvexPolygon q({{1, 1}, {0.6, 1}, {1, 0.6}});
  for (const auto& [a, b] : {std::pair{&p, &q}, std::pair{&q, &p}})
    EXPECT_NEAR(widest_edge_gap(view(*a), view(*b)).gap, 0.6 / std::sqrt(2.0), kExact);
}

TEST(EdgeGap, OverlappingSquaresHaveNoSeparatingEdge)
{
  const ConvexPolygon p = box(0, 0, 1, 1), q = box(0.5, 0.25, 1.5, 1.25);
  // The least negative gap is the shallowest penetration: 0.5 along x (0.75 along y).
  EXPECT_NEAR(widest_edge_gap(view(p), view(q)).gap, -0.5, kExact);
}

// The separating axis theorem for convex polygons, against intersect(): a pair with an edge
// gap wider than the clip band has no overlap, a pair with an overlap has no such edge, and a
// pair without overlap has an edge whose gap is at least minus the band (touching).
TEST(EdgeGap, AgreesWithIntersectOnRandomPairs)
{
  Random random(77);
  int apart = 0, overlapping = 0;
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const Pair pq = random_pair(random);
    const PolygonView p = view(pq.p), q = view(pq.q);
    const double band = geometry::kOnLineTolerance * pair_scale(pq.p, pq.q);
    const EdgeGap w = widest_edge_gap(p, q);
    ASSERT_LT(w.edge, p.n + q.n);
    ASSERT_EQ(w.gap, edge_gap(p, q, w.edge));
    const Overlap o = intersect(pq.p, pq.q);
    if (w.gap > band)
    {
      ASSERT_EQ(o.area, 0.0) << "pair " << k << ", gap " << w.gap;
      ++apart;
    }
    if (o.area > 0.0)
    {
      ASSERT_LE(w.gap, band) << "pair " << k;
      ++overlapping;
    }
    else
      ASSERT_GE(w.gap, -band) << "pair " << k << ": apart, but no edge separates";
    // Swapping the polygons renumbers the edges and keeps the gap.
    ASSERT_NEAR(widest_edge_gap(q, p).gap, w.gap, band) << "pair " << k;
  }
  // Both kinds are common among the pairs drawn; if not, the test tests nothing.
  EXPECT_GT(apart, kRandomPairs / 20);
  EXPECT_GT(overlapping, kRandomPairs / 4);
}

// ---------------------------------------------------------------- random properties

TEST(OverlapProperties, BoundedBySmallerAreaAndSymmetric)
{
  Random random(20240601);
  int partial = 0;
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const Pair pq = random_pair(random);
    const ConvexPolygon &p = pq.p, &q = pq.q;
    const Overlap a = intersect(p, q), b = intersect(q, p);
    const double min_area = std::min(p.area(), q.area());
    ASSERT_LE(a.area, min_area * (1.0 + kAreaRelative)) << "pair " << k;
    ASSERT_GE(a.area, 0.0);
    ASSERT_NEAR(a.area, b.area, kAreaRelative * min_area) << "pair " << k;
    ASSERT_EQ(a.polygon.empty(), a.area == 0.0);
    if (a.area > 0.0 && b.area > 0.0)
    {
      const double tol = centroid_tolerance(p, q, std::min(a.area, b.area));
      ASSERT_NEAR((a.centroid - b.centroid).norm(), 0.0, tol) << "pair " << k;
      ASSERT_NEAR(test::shoelace_area(a.polygon), a.area, kAreaRelative * min_area);
    }
    partial += a.has_chord ? 1 : 0;
  }
  // The pairs are drawn so that partial overlaps are common; if not, the test tests nothing.
  EXPECT_GT(partial, kRandomPairs / 4);
}

TEST(OverlapProperties, CentroidInsideBothAndChordOnBothBoundaries)
{
  Random random(777);
  int chords = 0;
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const Pair pq = random_pair(random);
    const ConvexPolygon &p = pq.p, &q = pq.q;
    const Overlap o = intersect(p, q);
    expect_all_finite(o);
    const double band = kOnBoundaryBands * geometry::kOnLineTolerance * pair_scale(p, q);
    if (o.area > 0.0)
    {
      const double tol = centroid_tolerance(p, q, o.area);
      ASSERT_GE(boundary_distance(p, o.centroid), -tol) << "pair " << k;
      ASSERT_GE(boundary_distance(q, o.centroid), -tol) << "pair " << k;
      for (const Vec2& v : o.polygon)
      {
        ASSERT_GE(boundary_distance(p, v), -band) << "pair " << k;
        ASSERT_GE(boundary_distance(q, v), -band) << "pair " << k;
      }
    }
    if (o.has_chord)
    {
      ++chords;
      for (const Vec2& c : {o.chord_a, o.chord_b})
      {
        ASSERT_LE(std::abs(boundary_distance(p, c)), band) << "pair " << k;
        ASSERT_LE(std::abs(boundary_distance(q, c)), band) << "pair " << k;
      }
      ASSERT_GT(o.chord_length(), 0.0);
    }
  }
  EXPECT_GT(chords, kRandomPairs / 4);
}

TEST(OverlapProperties, InvariantUnderCommonRigidMotion)
{
  Random random(4242);
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const Pair pq = random_pair(random);
    const RigidTransform t{random.uniform(0.0, 2.0 * kPi),
                           Vec2(random.uniform(-10.0, 10.0), random.uniform(-10.0, 10.0))};
    const ConvexPolygon p2 = pq.p.transformed(t), q2 = pq.q.transformed(t);
    const Overlap a = intersect(pq.p, pq.q), b = intersect(p2, q2);
    const double min_area = std::min(pq.p.area(), pq.q.area());
    ASSERT_NEAR(a.area, b.area, kAreaRelative * min_area) << "pair " << k;
    if (a.area > 0.0 && b.area > 0.0)
    {
      // Lever arm: the translation adds |t| to the distance from the origin.
      const double tol = centroid_tolerance(pq.p, pq.q, std::min(a.area, b.area)) *
                         (1.0 + t.translation.norm() / pair_scale(pq.p, pq.q));
      ASSERT_NEAR((t.apply(a.centroid) - b.centroid).norm(), 0.0, tol) << "pair " << k;
    }
  }
}

// Q contains P: shrink Q about a random interior point (a homothety with factor < 1 maps a
// convex set into itself). The overlap is P, there is no crossing, in either order.
TEST(OverlapProperties, ContainedPolygonIsTheOverlap)
{
  Random random(99);
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const ConvexPolygon q =
        test::random_polygon(random, Vec2(random.uniform(-5, 5), random.uniform(-5, 5)));
    const Vec2 centre = test::random_interior_point(random, q);
    const double s = random.uniform(0.05, 0.95);
    std::vector<Vec2> shrunk;
    for (const Vec2& v : q.vertices())
      shrunk.push_back(centre + s * (v - centre));
    const ConvexPolygon p(shrunk);
    for (const Overlap& o : {intersect(p, q), intersect(q, p)})
    {
      ASSERT_NEAR(o.area, p.area(), kAreaRelative * p.area()) << "case " << k;
      ASSERT_NEAR((o.centroid - p.centroid()).norm(), 0.0, centroid_tolerance(p, q, p.area()))
          << "case " << k;
      ASSERT_FALSE(o.has_chord) << "case " << k;
    }
  }
}

TEST(OverlapProperties, ReusedOutputGivesIdenticalResults)
{
  Random random(5);
  Overlap reused;
  for (int k = 0; k < kRandomPairs; ++k)
  {
    const Pair pq = random_pair(random);
    const Overlap fresh = intersect(pq.p, pq.q);
    intersect(pq.p, pq.q, reused);
    ASSERT_EQ(reused.area, fresh.area) << "pair " << k;
    ASSERT_EQ(reused.centroid, fresh.centroid) << "pair " << k;
    ASSERT_EQ(reused.polygon, fresh.polygon) << "pair " << k;
    ASSERT_EQ(reused.has_chord, fresh.has_chord) << "pair " << k;
    if (fresh.has_chord)
    {
      ASSERT_EQ(reused.chord_a, fresh.chord_a) << "pair " << k;
      ASSERT_EQ(reused.chord_b, fresh.chord_b) << "pair " << k;
    }
    ASSERT_EQ(reused.chord_length(), fresh.chord_length()) << "pair " << k;
  }
}

} // namespace
} // namespace rubble
