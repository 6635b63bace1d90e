#pragma once
/// @file
/// The paper's particle generator (§3.1): angular convex polygons inscribed in ellipses,
/// sized from a particle size distribution, placed as a loose assembly in a circle.
///
/// Sizes are equivalent diameters (circle of equal area). In 2D the mass of a particle is
/// proportional to its area, so "mass passing" means "area passing".

#include "rubble/geometry/convex_polygon.h"
#include "rubble/random.h"

#include <vector>

namespace rubble
{

/// One point of a grading curve: the mass fraction of particles finer than `diameter`.
struct GradingPoint
{
  double diameter = 0.0; ///< m, equivalent diameter
  double passing = 0.0;  ///< mass fraction in [0, 1]
};

/// Checks a grading curve: at least 2 points, diameters > 0 and increasing, passing
/// non-decreasing from exactly 0 at the first point to exactly 1 at the last.
/// Throws rubble::Error naming the offending point.
void validate_grading(const std::vector<GradingPoint>& grading);

/// Mass (area) fraction of `particles` with equivalent diameter <= `diameter`.
double mass_passing(const std::vector<ConvexPolygon>& particles, double diameter);

/// `count` equivalent diameters whose mass distribution follows `grading` (piecewise linear
/// in diameter between the points). Stratified: one sample from each 1/count quantile of the
/// number distribution, so the grading is matched closely even for small counts.
std::vector<double> sample_diameters(const std::vector<GradingPoint>& grading, int count,
                                     Random& random);

/// Shapes of the particle types (defaults follow the paper's angular rockfill).
struct ShapeDef
{
  int n_types = 8;               ///< number of distinct particle types (templates)
  int edges_min = 5;             ///< fewest edges of a type, >= 3
  int edges_max = 8;             ///< most edges of a type, >= edges_min
  double aspect_ratio_min = 1.0; ///< smallest ellipse aspect ratio (major/minor), >= 1
  double aspect_ratio_max = 1.6; ///< largest ellipse aspect ratio, >= aspect_ratio_min
  /// Random shift of each vertex's angle, as a fraction of the even angular spacing, in
  /// [0, 1): 0 gives regular angular spacing; below 1 the vertices never swap order.
  double angular_jitter = 0.6;
};

/// A convex polygon with `edges` vertices on the ellipse with semi-axes (aspect_ratio, 1),
/// vertex angles evenly spaced and jittered by `angular_jitter`. Not yet scaled or rotated.
ConvexPolygon make_ellipse_polygon(int edges, double aspect_ratio, double angular_jitter,
                                   Random& random);

/// `def.n_types` type templates, each of unit area with its centroid at the origin.
std::vector<ConvexPolygon> make_shape_types(const ShapeDef& def, Random& random);

/// Placement of an assembly in a circular region.
struct PlacementDef
{
  Vec2 centre{0.0, 0.0}; ///< m
  /// m; 0 means "derive from solid_fraction".
  double region_diameter = 0.0;
  /// Solid area over region area used to size the region when region_diameter == 0.
  double solid_fraction = 0.35;
  int max_attempts = 20000; ///< random positions tried per particle before giving up
};

/// The placed assembly.
struct Assembly
{
  std::vector<ConvexPolygon> particles; ///< world coordinates, largest first
  std::vector<int> type;                ///< type template index of each particle
  double region_diameter = 0.0;         ///< m
  long attempts = 0;                    ///< positions tried in total
};

/// Generates `diameters.size()` particles (types drawn uniformly, random orientation) and
/// places them without overlap in the circle, largest first, with a uniform grid so that the
/// cost is O(N). Throws rubble::Error if a particle cannot be placed.
Assembly generate_assembly(const std::vector<ConvexPolygon>& types,
                           const std::vector<double>& diameters, const PlacementDef& placement,
                           Random& random);

} // namespace rubble
