#pragma once
/// @file
/// Small helpers shared by the geometry tests: error-message checks, exact reference
/// computations that do not go through the library, and random convex polygons.

#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/random.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <string>
#include <vector>

namespace rubble::test
{

inline constexpr double kPi = 3.14159265358979323846;

/// Runs `f`, which must throw rubble::Error; returns the full message (what()), or "" after
/// recording a failure if it does not throw.
template <class F>
std::string error_message(F&& f)
{
  try
  {
    f();
  }
  catch (const rubble::Error& e)
  {
    return e.what();
  }
  catch (const std::exception& e)
  {
    ADD_FAILURE() << "threw a std::exception that is not rubble::Error: " << e.what();
    return {};
  }
  ADD_FAILURE() << "did not throw rubble::Error";
  return {};
}

/// True if `text` contains `word`, ignoring ASCII case.
inline bool mentions(const std::string& text, const std::string& word)
{
  auto lower = [](std::string s)
  {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
  };
  return lower(text).find(lower(word)) != std::string::npos;
}

/// Shoelace signed area of a vertex loop (positive when counter-clockwise).
inline double shoelace_area(const std::vector<Vec2>& v)
{
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i)
    twice += cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * twice;
}

/// Signed distance of `x` from the boundary of the counter-clockwise convex polygon `poly`:
/// positive inside, negative outside (exact for points inside or near the boundary).
inline double boundary_distance(const ConvexPolygon& poly, const Vec2& x)
{
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.n_vertices(); ++i)
  {
    const Vec2 a = poly.vertex(i), e = poly.vertex(i + 1) - a;
    d = std::min(d, cross(e, x - a) / e.norm());
  }
  return d;
}

/// True if every turn of the loop `v` is strictly counter-clockwise.
inline bool strictly_convex_ccw(const std::vector<Vec2>& v)
{
  const std::size_t n = v.size();
  if (n < 3)
    return false;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vec2 e1 = v[i] - v[(i + n - 1) % n], e2 = v[(i + 1) % n] - v[i];
    if (!(cross(e1, e2) > 0.0))
      return false;
  }
  return true;
}

/// Limits of the random convex polygons below. Reason: they bound L x perimeter / area by
/// ~250 (L = bounding-box diagonal of the larger of two such polygons), so the rounding of a
/// shoelace sum over <= 24 terms taken about an origin up to L away stays below
/// 24 x 1.1e-16 x 250 = 6.6e-13 of an area, inside the 1e-12 relative budgets of the tests.
inline constexpr int kRandomEdgesMin = 3, kRandomEdgesMax = 12;
inline constexpr double kRandomScaleMin = 0.5, kRandomScaleMax = 1.5;
inline constexpr double kRandomAspectMax = 2.0;
inline constexpr double kRandomJitterMax = 0.6;

/// A random convex polygon: `make_ellipse_polygon` with random edge count, aspect ratio and
/// jitter within the limits above, scaled, rotated, and with its centroid moved to `at`.
inline ConvexPolygon random_polygon(Random& random, const Vec2& at = Vec2::Zero())
{
  const int edges = random.integer(kRandomEdgesMin, kRandomEdgesMax);
  const double aspect = random.uniform(1.0, kRandomAspectMax);
  const double jitter = random.uniform(0.0, kRandomJitterMax);
  const ConvexPolygon raw = make_ellipse_polygon(edges, aspect, jitter, random);
  const double s = random.uniform(kRandomScaleMin, kRandomScaleMax);
  std::vector<Vec2> v;
  for (const Vec2& p : raw.vertices())
    v.push_back(s * (p - raw.centroid()));
  return ConvexPolygon(std::move(v))
      .transformed(RigidTransform{random.uniform(0.0, 2.0 * kPi), at});
}

/// A random point strictly inside `poly`: a convex combination of its vertices with weights
/// in [0.1, 1], so it is bounded away from the boundary.
inline Vec2 random_interior_point(Random& random, const ConvexPolygon& poly)
{
  Vec2 point = Vec2::Zero();
  double weight = 0.0;
  for (const Vec2& v : poly.vertices())
  {
    const double w = random.uniform(0.1, 1.0);
    point += w * v;
    weight += w;
  }
  return point / weight;
}

} // namespace rubble::test
