// The particle generator (paper §3.1): ellipse-inscribed polygons, unit-area type templates,
// grading-curve validation, stratified diameter sampling against the closed-form number
// distribution, and assembly placement (no overlap, inside the region, area conserved,
// deterministic), including the error for an assembly that cannot be placed.

#include "geometry_test_util.h"
#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/overlap.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/random.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <gtest/gtest.h>
#include <numeric>
#include <string>
#include <vector>

namespace rubble
{
namespace
{
using test::error_message;
using test::kPi;
using test::mentions;

/// Tolerance of unit-size quantities computed with cos/sin, a square root and sums of ~40
/// products: each carries ~1e-16, so 1e-12 leaves four orders of margin (and is the
/// contract's own figure for "on the ellipse", "unit area", "centroid at the origin").
constexpr double kUnitTolerance = 1e-12;

/// Relative tolerance of conserved sums over an assembly (300 areas of ~1e-16 relative
/// rounding each, from scaling, rotating and translating a template).
constexpr double kConservation = 1e-12;

// The 3-point grading curve used below: 0 % passing at 10 mm, 50 % at 20 mm, 100 % at 40 mm.
constexpr double kD0 = 0.01, kD1 = 0.02, kD2 = 0.04;
constexpr double kP1 = 0.5;
const std::vector<GradingPoint> kCurve = {{kD0, 0.0}, {kD1, kP1}, {kD2, 1.0}};

// Closed form of that curve's number distribution. The mass density m = dP/dd is constant on
// each segment and the number density is m / d^2 (mass ~ area ~ d^2 in 2D), so segment i
// holds number weight m_i (1/d_i - 1/d_{i+1}); the number-mean of d^2 is (sum of the mass,
// 1) over (sum of the number weights).
constexpr double kM0 = kP1 / (kD1 - kD0), kM1 = (1.0 - kP1) / (kD2 - kD1);
constexpr double kW0 = kM0 * (1.0 / kD0 - 1.0 / kD1), kW1 = kM1 * (1.0 / kD1 - 1.0 / kD2);
constexpr double kMeanD2 = 1.0 / (kW0 + kW1);

constexpr int kSampleCount = 5000;

/// Bound on the error of the sampled mass passing at the interior point d1. Reason: with one
/// sample per 1/N quantile, each sample's d^2 differs from its stratum's mean d^2 by at most
/// the stratum's range of d^2; the ranges telescope, so the total mass S = sum d^2 is within
/// d2^2 of N E[d^2], and the mass below d1 within 2 d1^2 (the telescoped ranges plus the one
/// stratum that straddles d1). Then |S1/S - P1| <= (2 d1^2 + P1 d2^2) / (N E[d^2] - d2^2).
constexpr double kMassPassingBound =
    (2.0 * kD1 * kD1 + kP1 * kD2 * kD2) / (kSampleCount * kMeanD2 - kD2 * kD2);

/// Inverse of the number CDF of kCurve, in closed form: the diameter below which a fraction u
/// of the particles (by number) lies.
double number_quantile(double u)
{
  const double w = u * (kW0 + kW1);
  if (w <= kW0)
    return 1.0 / (1.0 / kD0 - w / kM0);
  return 1.0 / (1.0 / kD1 - (w - kW0) / kM1);
}

double mass_passing_of_diameters(const std::vector<double>& d, double limit)
{
  double finer = 0.0, total = 0.0;
  for (double x : d)
  {
    total += x * x;
    if (x <= limit)
      finer += x * x;
  }
  return finer / total;
}

// ---------------------------------------------------------------- ellipse polygons

TEST(EllipsePolygon, VerticesOnTheEllipseAndConvex)
{
  Random random(1);
  for (int edges : {3, 4, 5, 8, 16, 40})
    for (double aspect : {1.0, 1.5, 3.0})
      for (double jitter : {0.0, 0.5, 0.95})
      {
        const ConvexPolygon p = make_ellipse_polygon(edges, aspect, jitter, random);
        ASSERT_EQ(p.n_vertices(), static_cast<std::size_t>(edges));
        EXPECT_TRUE(test::strictly_convex_ccw(p.vertices()));
        for (const Vec2& v : p.vertices())
        {
          const double x = v.x() / aspect, y = v.y();
          EXPECT_NEAR(x * x + y * y, 1.0, kUnitTolerance) << edges << " " << aspect;
        }
      }
}

TEST(EllipsePolygon, WithoutJitterIsTheAffineRegularPolygon)
{
  Random random(2);
  for (int edges : {3, 6, 7, 12})
    for (double aspect : {1.0, 2.0})
    {
      const ConvexPolygon p = make_ellipse_polygon(edges, aspect, 0.0, random);
      // A regular n-gon inscribed in the unit circle, stretched by `aspect` along x.
      const double area = aspect * 0.5 * edges * std::sin(2.0 * kPi / edges);
      EXPECT_NEAR(p.area(), area, kUnitTolerance * area);
      // Symmetric about the x axis (vertex 0 is at angle 0): centroid on it.
      EXPECT_NEAR(p.centroid().y(), 0.0, kUnitTolerance);
      for (int i = 0; i < edges; ++i)
      {
        const double theta = 2.0 * kPi * i / edges;
        EXPECT_NEAR((p.vertex(static_cast<std::size_t>(i)) -
                     Vec2(aspect * std::cos(theta), std::sin(theta)))
                        .norm(),
                    0.0, kUnitTolerance);
      }
    }
}

TEST(EllipsePolygon, InvalidArguments)
{
  Random random(3);
  const std::string m1 = error_message([&] { make_ellipse_polygon(2, 1.0, 0.0, random); });
  EXPECT_TRUE(mentions(m1, "at least 3 edges")) << m1;
  const std::string m2 = error_message([&] { make_ellipse_polygon(5, 0.9, 0.0, random); });
  EXPECT_TRUE(mentions(m2, "aspect ratio")) << m2;
  for (double jitter : {1.0, -0.1})
  {
    const std::string m3 = error_message([&] { make_ellipse_polygon(5, 1.0, jitter, random); });
    EXPECT_TRUE(mentions(m3, "jitter")) << m3;
  }
}

// ---------------------------------------------------------------- shape types

TEST(ShapeTypes, UnitAreaCentredWithinEdgeRange)
{
  Random random(4);
  ShapeDef wide;
  wide.n_types = 200;
  wide.edges_min = 3;
  wide.edges_max = 12;
  wide.aspect_ratio_min = 1.0;
  wide.aspect_ratio_max = 2.5;
  wide.angular_jitter = 0.9;
  for (const ShapeDef& def : {ShapeDef{}, wide})
  {
    const std::vector<ConvexPolygon> types = make_shape_types(def, random);
    ASSERT_EQ(types.size(), static_cast<std::size_t>(def.n_types));
    std::vector<int> seen(static_cast<std::size_t>(def.edges_max + 1), 0);
    for (const ConvexPolygon& t : types)
    {
      EXPECT_NEAR(t.area(), 1.0, kUnitTolerance);
      EXPECT_NEAR(t.centroid().norm(), 0.0, kUnitTolerance);
      const int n = static_cast<int>(t.n_vertices());
      EXPECT_GE(n, def.edges_min);
      EXPECT_LE(n, def.edges_max);
      EXPECT_TRUE(test::strictly_convex_ccw(t.vertices()));
      if (n >= def.edges_min && n <= def.edges_max)
        ++seen[static_cast<std::size_t>(n)];
    }
    // Edge counts are drawn uniformly from the inclusive range: with 200 types over 10
    // counts, missing either end has probability 2 x 0.9^200 ~ 1e-9.
    if (def.n_types == wide.n_types)
    {
      EXPECT_GT(seen[static_cast<std::size_t>(def.edges_min)], 0);
      EXPECT_GT(seen[static_cast<std::size_t>(def.edges_max)], 0);
    }
  }
}

TEST(ShapeTypes, Deterministic)
{
  Random a(77), b(77);
  const std::vector<ConvexPolygon> ta = make_shape_types(ShapeDef{}, a);
  const std::vector<ConvexPolygon> tb = make_shape_types(ShapeDef{}, b);
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t i = 0; i < ta.size(); ++i)
    EXPECT_EQ(ta[i].vertices(), tb[i].vertices());
}

TEST(ShapeTypes, InvalidDefinitions)
{
  Random random(5);
  ShapeDef none;
  none.n_types = 0;
  EXPECT_TRUE(mentions(error_message([&] { make_shape_types(none, random); }), "type"));
  ShapeDef edges;
  edges.edges_min = 7;
  edges.edges_max = 6;
  EXPECT_TRUE(mentions(error_message([&] { make_shape_types(edges, random); }), "edges_max"));
  ShapeDef aspect;
  aspect.aspect_ratio_min = 1.5;
  aspect.aspect_ratio_max = 1.2;
  EXPECT_TRUE(
      mentions(error_message([&] { make_shape_types(aspect, random); }), "aspect_ratio_max"));
}

// ---------------------------------------------------------------- grading curves

TEST(Grading, ValidCurvesPass)
{
  EXPECT_NO_THROW(validate_grading(kCurve));
  EXPECT_NO_THROW(validate_grading({{0.01, 0.0}, {0.02, 1.0}}));
  // A flat stretch (no mass between two sizes) is allowed.
  EXPECT_NO_THROW(validate_grading({{0.01, 0.0}, {0.02, 0.5}, {0.03, 0.5}, {0.04, 1.0}}));
}

TEST(Grading, BadCurvesAreRejected)
{
  struct Case
  {
    std::vector<GradingPoint> curve;
    std::vector<std::string> words; // the message must mention each
  };
  const std::vector<Case> cases = {
      {{}, {"at least 2 points", "got 0"}},
      {{{0.01, 0.0}}, {"at least 2 points", "got 1"}},
      {{{0.02, 0.0}, {0.01, 1.0}}, {"point 2", "not coarser"}},
      {{{0.01, 0.0}, {0.02, 0.5}, {0.02, 1.0}}, {"point 3", "not coarser"}},
      {{{0.01, 0.1}, {0.02, 1.0}}, {"first point", "0 %"}},
      {{{0.01, 0.0}, {0.02, 0.9}}, {"last point", "100 %"}},
      {{{0.01, 0.0}, {0.02, 0.6}, {0.03, 0.4}, {0.04, 1.0}}, {"point 3", "less passing"}},
      {{{-0.01, 0.0}, {0.02, 1.0}}, {"point 1", "non-positive diameter"}},
      {{{0.0, 0.0}, {0.02, 1.0}}, {"point 1", "non-positive diameter"}},
      {{{0.01, 0.0}, {0.02, 1.5}}, {"point 2", "outside"}},
  };
  for (const Case& c : cases)
  {
    std::string where;
    const std::string m = error_message(
        [&]
        {
          try
          {
            validate_grading(c.curve);
          }
          catch (const Error& e)
          {
            where = e.where();
            throw;
          }
        });
    for (const std::string& w : c.words)
      EXPECT_TRUE(mentions(m, w)) << "'" << w << "' not in: " << m;
    EXPECT_EQ(where, "particles.grading") << m;
  }
}

TEST(Grading, MassPassingOfPolygons)
{
  // Squares of side 1 and 2: areas 1 and 4, equivalent diameters sqrt(4/pi) and sqrt(16/pi).
  const std::vector<ConvexPolygon> squares = {ConvexPolygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}}),
                                              ConvexPolygon({{5, 0}, {7, 0}, {7, 2}, {5, 2}})};
  const double d_small = std::sqrt(4.0 / kPi), d_big = std::sqrt(16.0 / kPi);
  EXPECT_EQ(mass_passing(squares, 0.5 * d_small), 0.0);
  EXPECT_NEAR(mass_passing(squares, 0.5 * (d_small + d_big)), 1.0 / 5.0, kUnitTolerance);
  EXPECT_EQ(mass_passing(squares, 2.0 * d_big), 1.0);
  EXPECT_EQ(mass_passing({}, 1.0), 0.0);
}

// ---------------------------------------------------------------- diameter sampling

TEST(SampleDiameters, WithinRangeAndMatchesTheGrading)
{
  Random random(6);
  const std::vector<double> d = sample_diameters(kCurve, kSampleCount, random);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kSampleCount));
  for (double x : d)
  {
    EXPECT_GE(x, kD0);
    EXPECT_LE(x, kD2);
  }
  EXPECT_NEAR(mass_passing_of_diameters(d, kD1), kP1, kMassPassingBound);
  EXPECT_EQ(mass_passing_of_diameters(d, kD2), 1.0);
  // The bound is meaningful: well below the 50 % being matched.
  EXPECT_LT(kMassPassingBound, 0.01);
}

// The header's stratification, checked against the closed-form number distribution: the
// k-th smallest of N samples lies in the k-th 1/N quantile interval.
TEST(SampleDiameters, OneSamplePerQuantile)
{
  Random random(7);
  std::vector<double> d = sample_diameters(kCurve, kSampleCount, random);
  std::sort(d.begin(), d.end());
  for (int k = 0; k < kSampleCount; ++k)
  {
    const double lo = number_quantile(static_cast<double>(k) / kSampleCount);
    const double hi = number_quantile(static_cast<double>(k + 1) / kSampleCount);
    const double x = d[static_cast<std::size_t>(k)];
    // Rounding of the two closed forms: a few ulps of the diameter.
    ASSERT_GE(x, lo * (1.0 - kUnitTolerance)) << "sample " << k;
    ASSERT_LE(x, hi * (1.0 + kUnitTolerance)) << "sample " << k;
  }
}

TEST(SampleDiameters, NoSamplesInAFlatStretch)
{
  Random random(8);
  const std::vector<GradingPoint> gap = {{0.01, 0.0}, {0.02, 0.5}, {0.03, 0.5}, {0.04, 1.0}};
  for (double x : sample_diameters(gap, 2000, random))
    EXPECT_TRUE(x <= 0.02 || x >= 0.03) << x;
}

TEST(SampleDiameters, Deterministic)
{
  Random a(9), b(9), c(10);
  const std::vector<double> da = sample_diameters(kCurve, 500, a);
  const std::vector<double> db = sample_diameters(kCurve, 500, b);
  const std::vector<double> dc = sample_diameters(kCurve, 500, c);
  EXPECT_EQ(da, db);
  EXPECT_NE(da, dc);
}

TEST(SampleDiameters, InvalidArguments)
{
  Random random(11);
  EXPECT_TRUE(mentions(error_message([&] { sample_diameters(kCurve, 0, random); }), "count"));
  EXPECT_TRUE(mentions(error_message(
                           [&] {
                             sample_diameters({{0.01, 0.0}}, 10, random);
                           }),
                       "at least 2 points"));
  const std::vector<double> one = sample_diameters(kCurve, 1, random);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_GE(one[0], kD0);
  EXPECT_LE(one[0], kD2);
}

// ---------------------------------------------------------------- assemblies

struct AssemblyCase
{
  std::vector<ConvexPolygon> types;
  std::vector<double> diameters;
  Assembly assembly;
};

AssemblyCase make_assembly(std::uint64_t seed, const PlacementDef& placement, int count = 300)
{
  Random random(seed);
  AssemblyCase c;
  c.types = make_shape_types(ShapeDef{}, random);
  c.diameters = sample_diameters(kCurve, count, random);
  c.assembly = generate_assembly(c.types, c.diameters, placement, random);
  return c;
}

/// Default loose assembly, and a denser one with more near contacts (random sequential
/// placement of these shapes jams well above 0.5, so 20000 attempts per particle suffice).
class AssemblyAtSolidFraction : public ::testing::TestWithParam<double>
{
};

TEST_P(AssemblyAtSolidFraction, NoOverlapInsideRegionAreaConserved)
{
  PlacementDef placement;
  placement.centre = Vec2(0.3, -0.2);
  placement.solid_fraction = GetParam();
  const AssemblyCase c = make_assembly(12, placement);
  const Assembly& a = c.assembly;
  const std::size_t n = c.diameters.size();
  ASSERT_EQ(a.particles.size(), n);
  ASSERT_EQ(a.type.size(), n);
  EXPECT_GE(a.attempts, static_cast<long>(n));
  for (int t : a.type)
  {
    EXPECT_GE(t, 0);
    EXPECT_LT(t, static_cast<int>(c.types.size()));
  }

  // Sizes: largest first, each the requested equivalent diameter, total area pi d^2 / 4.
  std::vector<double> sorted = c.diameters;
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  double area = 0.0, expected_area = 0.0, sum_d2 = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    EXPECT_NEAR(a.particles[i].equivalent_diameter(), sorted[i], kConservation * sorted[i]);
    area += a.particles[i].area();
    expected_area += kPi * sorted[i] * sorted[i] / 4.0;
    sum_d2 += sorted[i] * sorted[i];
  }
  EXPECT_NEAR(area, expected_area, kConservation * expected_area);
  // Region sized from the solid fraction: pi D^2 / 4 x fraction = pi / 4 x sum d^2.
  EXPECT_NEAR(a.region_diameter, std::sqrt(sum_d2 / placement.solid_fraction),
              kConservation * a.region_diameter);

  // Inside the region circle.
  const double radius = 0.5 * a.region_diameter;
  for (const ConvexPolygon& p : a.particles)
    for (const Vec2& v : p.vertices())
      ASSERT_LE((v - placement.centre).norm(), radius * (1.0 + kConservation));

  // No pair overlaps (all pairs, both argument orders).
  Overlap o;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
    {
      intersect(a.particles[i], a.particles[j], o);
      ASSERT_FALSE(o.overlapping()) << i << " " << j << " area " << o.area;
      intersect(a.particles[j], a.particles[i], o);
      ASSERT_FALSE(o.overlapping()) << j << " " << i << " area " << o.area;
    }
}

INSTANTIATE_TEST_SUITE_P(Assembly, AssemblyAtSolidFraction, ::testing::Values(0.35, 0.5));

TEST(Assembly, GivenRegionDiameterIsUsed)
{
  Random random(13);
  const std::vector<ConvexPolygon> types = make_shape_types(ShapeDef{}, random);
  const std::vector<double> d = sample_diameters(kCurve, 100, random);
  double sum_d2 = 0.0;
  for (double x : d)
    sum_d2 += x * x;
  PlacementDef placement;
  placement.region_diameter = 2.0 * std::sqrt(sum_d2 / 0.3); // solid fraction 0.075
  const Assembly a = generate_assembly(types, d, placement, random);
  EXPECT_EQ(a.region_diameter, placement.region_diameter);
  for (const ConvexPolygon& p : a.particles)
    for (const Vec2& v : p.vertices())
      ASSERT_LE(v.norm(), 0.5 * placement.region_diameter * (1.0 + kConservation));
}

TEST(Assembly, SameSeedIsBitIdentical)
{
  const AssemblyCase a = make_assembly(21, PlacementDef{});
  const AssemblyCase b = make_assembly(21, PlacementDef{});
  ASSERT_EQ(a.assembly.particles.size(), b.assembly.particles.size());
  EXPECT_EQ(a.assembly.type, b.assembly.type);
  EXPECT_EQ(a.assembly.attempts, b.assembly.attempts);
  EXPECT_EQ(a.assembly.region_diameter, b.assembly.region_diameter);
  for (std::size_t i = 0; i < a.assembly.particles.size(); ++i)
    ASSERT_EQ(a.assembly.particles[i].vertices(), b.assembly.particles[i].vertices()) << i;

  const AssemblyCase c = make_assembly(22, PlacementDef{});
  bool differs = false;
  for (std::size_t i = 0; i < c.assembly.particles.size() && !differs; ++i)
    differs = c.assembly.particles[i].vertices() != a.assembly.particles[i].vertices();
  EXPECT_TRUE(differs);
}

TEST(Assembly, ImpossiblePlacementTellsToLowerTheSolidFraction)
{
  // 95 % solid: far beyond what random sequential placement of polygons can reach.
  PlacementDef placement;
  placement.solid_fraction = 0.95;
  placement.max_attempts = 500; // keeps the failing run short; the limit is what is tested
  Random random(14);
  const std::vector<ConvexPolygon> types = make_shape_types(ShapeDef{}, random);
  const std::vector<double> d = sample_diameters(kCurve, 100, random);
  try
  {
    generate_assembly(types, d, placement, random);
    FAIL() << "placing at 95 % solid succeeded";
  }
  catch (const Error& e)
  {
    EXPECT_TRUE(mentions(e.problem(), "could not place")) << e.what();
    EXPECT_TRUE(mentions(e.problem(), "500 attempts")) << e.what();
    EXPECT_TRUE(mentions(e.hint(), "lower particles.solid_fraction")) << e.what();
  }
}

TEST(Assembly, RegionSmallerThanAParticle)
{
  Random random(15);
  const std::vector<ConvexPolygon> types = make_shape_types(ShapeDef{}, random);
  const std::vector<double> d = sample_diameters(kCurve, 20, random);
  PlacementDef placement;
  placement.region_diameter = 0.5 * kD0; // smaller than the finest particle
  const std::string m = error_message([&] { generate_assembly(types, d, placement, random); });
  EXPECT_TRUE(mentions(m, "smaller than a particle")) << m;
  EXPECT_TRUE(mentions(m, "region_diameter")) << m;
}

TEST(Assembly, InvalidSolidFraction)
{
  Random random(16);
  const std::vector<ConvexPolygon> types = make_shape_types(ShapeDef{}, random);
  const std::vector<double> d = sample_diameters(kCurve, 20, random);
  for (double f : {0.0, 1.0, -0.2})
  {
    PlacementDef placement;
    placement.solid_fraction = f;
    const std::string m = error_message([&] { generate_assembly(types, d, placement, random); });
    EXPECT_TRUE(mentions(m, "solid fraction")) << m;
  }
  EXPECT_TRUE(mentions(error_message([&] { generate_assembly({}, d, PlacementDef{}, random); }),
                       "no particle types"));
}

} // namespace
} // namespace rubble
