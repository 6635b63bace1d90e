#pragma once
/// @file
/// Intersection of two convex polygons: the overlap that drives the DEM contact force.
///
/// The overlap polygon is the part common to both. Its area and centroid give the magnitude
/// and the point of application of the contact force; the *contact chord* joins the two
/// points where the two boundaries cross, and the contact normal is perpendicular to it.
///
/// Degenerate cases and what they give (never NaN):
/// - apart, or touching without overlap (vertex on vertex, vertex on edge, edge on edge):
///   `area == 0`, `polygon` empty; `centroid` is the mean of the touching points when there are
///   any (the would-be contact point), otherwise the midpoint of the two centroids;
/// - one polygon inside the other, or identical polygons: the overlap is the inner polygon,
///   whose whole boundary is its own (or shared), so `has_chord == false` (a DEM then falls
///   back on the centroid-to-centroid direction);
/// - collinear overlapping edges: a stretch of boundary that lies on both polygons is
///   "shared"; a crossing point lies between a run of overlap edges on one polygon only and
///   a run on the other only, at the middle of the shared stretch between them if there is
///   one. With more than two crossing points (deep overlaps) the chord joins the two that
///   are farthest apart (the first such pair in counter-clockwise order on ties).
/// Without a chord, `chord_a == chord_b == centroid`.
///
/// Crossing points are found topologically: each overlap edge is tagged with the polygon(s)
/// whose boundary it lies on while clipping, and a crossing is where the tag changes.

#include "rubble/geometry/convex_polygon.h"

#include <vector>

namespace rubble
{

struct Overlap
{
  double area = 0.0;         ///< length^2; 0 when the polygons only touch or are apart
  Vec2 centroid{0.0, 0.0};   ///< centroid of the overlap (see file comment when area == 0)
  std::vector<Vec2> polygon; ///< counter-clockwise overlap vertices; empty if area == 0
  bool has_chord = false;    ///< true when two distinct crossing points exist
  Vec2 chord_a{0.0, 0.0};    ///< first boundary crossing point
  Vec2 chord_b{0.0, 0.0};    ///< second boundary crossing point

  bool overlapping() const noexcept { return area > 0.0; }
  /// Length of the contact chord (0 without chord).
  double chord_length() const noexcept { return has_chord ? (chord_b - chord_a).norm() : 0.0; }

  /// Scratch space reused between calls, so that hot loops do not allocate.
  std::vector<Vec2> scratch;
  std::vector<unsigned char> edge_tag, scratch_flags;
};

/// A borrowed view of a convex polygon's data, for engines that keep vertices in their own
/// arrays. @pre the vertices form a valid ConvexPolygon (counter-clockwise, strictly convex).
struct PolygonView
{
  const Vec2* vertices = nullptr;
  std::size_t n = 0;
  Box2 box;
  Vec2 centroid{0.0, 0.0};
};

inline PolygonView view(const ConvexPolygon& p)
{
  return {p.vertices().data(), p.n_vertices(), p.bounding_box(), p.centroid()};
}

/// The overlap of `p` and `q`, written into `out` (its buffers are reused: no allocation
/// once they have grown to the largest overlap seen).
void intersect(const PolygonView& p, const PolygonView& q, Overlap& out);

inline void intersect(const ConvexPolygon& p, const ConvexPolygon& q, Overlap& out)
{
  intersect(view(p), view(q), out);
}

/// Separating axes. The edges of p and q are numbered together: edge k < p.n is p's edge from
/// vertex k to k + 1, edge p.n + k is q's edge k.
///
/// The gap along edge `edge`: the smallest distance (length) of the other polygon's vertices
/// beyond that edge's line, on the outward side. Positive when the line separates p and q;
/// two convex polygons are apart exactly when some edge gives a positive gap.
/// @pre edge < p.n + q.n
double edge_gap(const PolygonView& p, const PolygonView& q, std::size_t edge);

/// The edge (numbered as for edge_gap) whose gap is the largest, and that gap: a separating
/// edge if the gap is positive.
struct EdgeGap
{
  std::size_t edge = 0;
  double gap = 0.0; ///< length
};
EdgeGap widest_edge_gap(const PolygonView& p, const PolygonView& q);

/// Convenience form that allocates.
inline Overlap intersect(const ConvexPolygon& p, const ConvexPolygon& q)
{
  Overlap o;
  intersect(p, q, o);
  return o;
}

} // namespace rubble
