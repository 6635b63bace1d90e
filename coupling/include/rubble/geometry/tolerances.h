#pragma once
/// @file
/// Every geometric tolerance in one place, each with its reason.
///
/// All tolerances are *relative*: they are multiplied by a length scale of the polygons
/// involved (the diagonal of their bounding box), so results do not change when a scene is
/// scaled from millimetre grains to metre blocks.

namespace rubble::geometry
{

/// Two vertices closer than this (relative to the polygon's bounding-box diagonal) are one.
/// Reason: generators and file input produce repeated points; 1e-12 is four orders above the
/// rounding of coordinates near the origin yet far below any physical feature.
inline constexpr double kDuplicateVertexTolerance = 1e-12;

/// A vertex whose turn angle has |sin| below this is collinear and is removed.
/// Reason: removing it changes the area by at most 0.5 * 1e-12 * |e1| * |e2|, which is within
/// the 1e-12 area budget of splits, and keeps the vertex count of fragments minimal.
inline constexpr double kCollinearSineTolerance = 1e-12;

/// A polygon whose area is below this times the squared bounding-box diagonal has no area.
/// Reason: slivers thinner than 1e-10 of their length cannot be meshed or integrated.
inline constexpr double kMinRelativeArea = 1e-10;

/// Half-width of the band, relative to the length scale, in which a point counts as lying on
/// a line or a boundary (clipping, splitting, crossing points). Reason: big enough to absorb
/// the rounding of an intersection point (about 1e-16 relative), small enough that the area
/// it can add or remove (band width times edge length) stays below 1e-13 relative.
inline constexpr double kOnLineTolerance = 1e-13;

/// Tolerance used by `ConvexPolygon::contains` (relative to the bounding-box diagonal).
inline constexpr double kContainsTolerance = 1e-12;

} // namespace rubble::geometry
