#pragma once
/// @file
/// Shapes shared by the crack-solver tests.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/scene_def.h"

#include <cmath>
#include <vector>

namespace rubble::testing
{

/// A regular n-gon of circumradius `radius` centred at the origin, its first vertex at
/// angle `phase` (default: on the +y axis, so that a 20-gon has vertices at top and bottom).
inline ConvexPolygon regular(int n, double radius, double phase = 0.5 * M_PI)
{
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i)
  {
    const double a = phase + 2.0 * M_PI * i / n;
    v.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return ConvexPolygon(v);
}

/// Sandstone of the paper's Table 1.
inline MaterialDef sandstone()
{
  MaterialDef m;
  m.name = "sandstone";
  m.youngs_modulus = 20.0e9;
  m.poisson_ratio = 0.24;
  m.ucs = 105.3e6;
  m.hoek_brown_mi = 13.0;
  return m;
}

/// A distorted mesh: an irregular pentagon (its TFI cells are all different quadrilaterals).
inline ConvexPolygon irregular_pentagon()
{
  return ConvexPolygon({{-0.5, -0.4}, {0.45, -0.5}, {0.6, 0.2}, {0.05, 0.55}, {-0.55, 0.25}});
}

} // namespace rubble::testing
