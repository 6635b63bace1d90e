#pragma once
/// @file
/// Measures of a pile of particles resting on a horizontal floor, for the cross-checks of
/// the DEM engines (examples/crosscheck/): the packing of a column between two walls and the
/// angle of repose of a free heap. Geometry only: they read shapes, never an engine.

#include "rubble/geometry/convex_polygon.h"

#include <vector>

namespace rubble
{

/// The particles moved (not rotated) into rows above the floor y = `floor_y`, between
/// x = -width / 2 and width / 2, as many per row as cells of the largest particle's extent
/// fit, rows 1.2 extents apart: a loose column ready to be dropped. @pre width > extent.
std::vector<ConvexPolygon> arrange_in_column(const std::vector<ConvexPolygon>& shapes, double width,
                                             double floor_y);

struct ColumnMeasures
{
  double solid_area = 0.0;       ///< m^2, sum of the particles' areas
  double height = 0.0;           ///< m, equivalent height: 2 x (area-weighted mean centroid height)
  double top = 0.0;              ///< m, highest vertex above the floor
  double packing_fraction = 0.0; ///< 1, solid_area / (width x height)
};

/// A column of particles standing on the floor y = `floor_y` between walls `width` apart.
/// The equivalent height is that of a uniform column with the same centre of area: a
/// column of uniform packing and height H has its centre of area at H / 2, so the measure
/// does not depend on the few grains that stick out of the top.
ColumnMeasures measure_column(const std::vector<ConvexPolygon>& shapes, double floor_y,
                              double width);

struct HeapMeasures
{
  double height = 0.0;          ///< m, top of the heap above the floor
  double angle_left = 0.0;      ///< rad, slope of the left flank
  double angle_right = 0.0;     ///< rad, slope of the right flank
  double angle_of_repose = 0.0; ///< rad, mean of the two flanks
};

/// A heap on the floor y = `floor_y`. Its surface profile is the highest vertex in each of
/// the vertical bins of width `bin` (about a grain); each flank's angle is the least-squares
/// slope of the profile between 20 % and 80 % of the heap's height (the toe and the rounded
/// top are left out).
HeapMeasures measure_heap(const std::vector<ConvexPolygon>& shapes, double floor_y, double bin);

} // namespace rubble
