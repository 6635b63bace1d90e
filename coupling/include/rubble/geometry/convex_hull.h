#pragma once
/// @file
/// Convex hull of a point set (Andrew's monotone chain), O(n log n).

#include "rubble/geometry/convex_polygon.h"

#include <vector>

namespace rubble
{

/// Indices into `points` of the hull's vertices, counter-clockwise, starting at the lowest
/// (then leftmost) point. Collinear points on the hull's edges are left out. Fewer than 3
/// indices when the points do not span an area.
/// `order` is scratch space (reused, so that repeated calls do not allocate).
void convex_hull(const std::vector<Vec2>& points, std::vector<std::size_t>& hull,
                 std::vector<std::size_t>& order);

/// Area of the polygon through `points[hull[k]]` (shoelace), length^2.
double hull_area(const std::vector<Vec2>& points, const std::vector<std::size_t>& hull);

} // namespace rubble
