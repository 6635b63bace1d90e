#pragma once
/// @file
/// An unstructured mesh of one convex polygon through gmsh's C++ API (libgmsh, the gmsh that
/// deal.II is built with; no deal.II types here).
///
/// Method: the polygon is a gmsh plane surface whose points are its vertices (so every
/// polygon vertex is a mesh node and the mesh covers the polygon exactly, up to rounding);
/// one characteristic length lc for all points, from the target cell count:
/// - triangles: Frontal-Delaunay (gmsh algorithm 6), lc from the area of an equilateral
///   triangle, A / N = (sqrt(3) / 4) lc^2;
/// - quadrilaterals: the same triangles recombined by the Blossom full-quad algorithm, which
///   yields quadrilaterals only; lc from A / N = lc^2 / 1.5 (what recombination gives).
/// The cell count of the result is compared with the target and lc corrected
/// (lc *= sqrt(N / target)) while it is off by more than kUnstructuredCountTolerance, up to
/// three times, keeping the closest. The full-quad recombination divides every boundary
/// segment in two, so a polygon with many short edges (a 20-gon at 120 cells) gets more
/// quadrilaterals than asked (about 180): its boundary needs them.
///
/// gmsh keeps global state, so calls are serialized by a mutex (the crack solver analyses
/// particles on several threads; meshing happens once per particle, its model is cached).

#include "rubble/fem/structured_mesh.h"

namespace rubble::fem
{

/// Relative deviation of the cell count from the target accepted without a second meshing.
/// Reason: "about target_elements" is what the scene asks; 20 % is the spread the structured
/// mesh also shows (its counts are products n_s x n_t).
inline constexpr double kUnstructuredCountTolerance = 0.2;

/// Meshes `polygon` with about `target_cells` triangles (`triangles`) or quadrilaterals.
/// Throws rubble::Error if gmsh fails or returns an invalid mesh.
CellMesh make_unstructured_mesh(const ConvexPolygon& polygon, int target_cells, bool triangles);

} // namespace rubble::fem
