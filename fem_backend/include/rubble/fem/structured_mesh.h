#pragma once
/// @file
/// A structured quadrilateral mesh of one convex polygon (no deal.II types).
///
/// Method: four polygon vertices are chosen as the corners of a logical square (the choice
/// that brings the corner angles closest to 90 degrees and the opposite sides closest in
/// length); the boundary arcs between them are divided into cells so that every polygon
/// vertex is a mesh node (the mesh covers the polygon exactly); the interior follows by
/// transfinite interpolation. If that leaves a cell non-convex, Laplacian smoothing of the
/// interior nodes (a Tutte embedding in the limit, valid for any convex boundary) repairs it.
/// A triangle gets its fourth corner at the middle of its longest edge.
///
/// Cell counts: n_s x n_t ~ target, with n_s / n_t the ratio of the mean side lengths, each at
/// least kMinCellsPerSide, and each side with at least one cell per polygon edge on it.

#include "rubble/geometry/convex_polygon.h"

#include <array>
#include <vector>

namespace rubble::fem
{

/// Fewest cells along a side of the logical square. Reason: a crack needs at least two cells
/// across a particle to have an interior tip; one-cell-thick meshes cannot carry bending.
inline constexpr int kMinCellsPerSide = 2;

struct QuadMesh
{
  std::vector<Vec2> nodes; ///< m
  /// Node indices per cell in deal.II's lexicographic order: (0,0), (1,0), (0,1), (1,1).
  std::vector<std::array<unsigned, 4>> cells;
  int n_s = 0;              ///< cells along the logical s direction
  int n_t = 0;              ///< cells along the logical t direction
  int smoothing_sweeps = 0; ///< Laplacian sweeps needed to make every cell convex (0 usually)
};

/// Meshes `polygon` with about `target_cells` quadrilaterals (>= 4). Throws rubble::Error if
/// no valid mesh results (not seen for convex input; it would be a bug).
/// The mesh is a function of the vertex list, not of its rounding: choices that are equal in
/// exact arithmetic (on a regular polygon, which four vertices are the corners) go to the
/// vertex order, so a mesh turns with its polygon. On a regular n-gon the corners start about
/// 0.15 turn after the first vertex (vertex 3 of 20), so that a polygon listed from a loaded
/// vertex, as a Brazilian disk is from its top, has no corner under its loads.
QuadMesh make_structured_quad_mesh(const ConvexPolygon& polygon, int target_cells);

/// A mesh of one polygon in the form the XFEM model takes (no deal.II types).
struct CellMesh
{
  std::vector<Vec2> nodes; ///< m
  /// Vertex indices per cell: quadrilaterals in deal.II's lexicographic order (0,0), (1,0),
  /// (0,1), (1,1); triangles counter-clockwise (deal.II's reference triangle order).
  std::vector<std::vector<unsigned>> cells;
  bool triangles = false;
};

/// The structured mesh of `polygon` with about `target_cells` cells: the quadrilaterals of
/// make_structured_quad_mesh, or (triangles) half as many quadrilaterals each split along the
/// diagonal that gives the larger smaller triangle (a triangle's 180 degree corner is never
/// split off as a degenerate triangle).
CellMesh make_structured_mesh(const ConvexPolygon& polygon, int target_cells, bool triangles);

/// Smallest over all cells and corners of the corner cross product divided by the cell area;
/// > 0 for a mesh of strictly convex cells, 0 for a cell with a straight (180 deg) corner.
double min_corner_quality(const QuadMesh& mesh);

} // namespace rubble::fem
