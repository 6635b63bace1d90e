#pragma once
/// @file
/// Splitting a convex polygon along a straight line (how a broken particle becomes two).
///
/// The line through `a` and `b` (infinite, not just the segment) divides the polygon into the
/// part on its left and the part on its right. Both parts are convex, share the cut edge, and
/// their areas add up to the parent's to rounding (tested to 1e-12 relative).

#include "rubble/geometry/convex_polygon.h"

#include <optional>

namespace rubble
{

enum class SplitStatus
{
  split,          ///< two pieces in `left` and `right`
  misses,         ///< the line does not meet the polygon
  grazes,         ///< the line only touches it (through a vertex or along an edge)
  sliver_rejected ///< a piece would be smaller than the requested area fraction
};

struct SplitResult
{
  SplitStatus status = SplitStatus::misses;
  std::optional<ConvexPolygon> left;  ///< piece on the left of a -> b (status == split)
  std::optional<ConvexPolygon> right; ///< piece on the right of a -> b (status == split)
  /// Area of the smaller piece over the parent's area (0 when the line misses or grazes).
  double smaller_area_fraction = 0.0;
};

/// Splits `polygon` along the line through `a` and `b` (a != b).
/// @param min_area_fraction  a piece smaller than this fraction of the parent is not made,
///                           and the result says `sliver_rejected`. In [0, 0.5).
SplitResult split(const ConvexPolygon& polygon, const Vec2& a, const Vec2& b,
                  double min_area_fraction = 0.0);

const char* to_string(SplitStatus s);

} // namespace rubble
