#pragma once
/// @file
/// Shapes shared by the crack-solver tests.

#include "rubble/geometry/convex_polygon.h"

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

} // namespace rubble::testing
