#pragma once
/// @file
/// A validated, strictly convex, counter-clockwise polygon in double precision.
///
/// This is the shape of every particle. Construction cleans and validates the input:
/// - at least 3 vertices, all finite;
/// - duplicate vertices (closer than kDuplicateVertexTolerance) are merged;
/// - clockwise input is reversed to counter-clockwise;
/// - collinear vertices (|sin turn| < kCollinearSineTolerance) are removed;
/// - the result must be strictly convex, wind once, and have non-zero area.
/// Otherwise the constructor throws rubble::Error saying what is wrong.
///
/// Units: whatever length unit the caller uses (rubble uses metres everywhere inside).

#include <Eigen/Core>
#include <vector>

namespace rubble
{

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// Axis-aligned bounding box.
struct Box2
{
  Vec2 lower{0.0, 0.0};
  Vec2 upper{0.0, 0.0};

  Vec2 extent() const { return upper - lower; }
  double diagonal() const { return extent().norm(); }
  bool overlaps(const Box2& other) const
  {
    return lower.x() <= other.upper.x() && other.lower.x() <= upper.x() &&
           lower.y() <= other.upper.y() && other.lower.y() <= upper.y();
  }
};

/// Rigid transform x -> R(angle) x + translation.
struct RigidTransform
{
  double angle = 0.0;         ///< rad, counter-clockwise
  Vec2 translation{0.0, 0.0}; ///< length unit of the polygon

  Vec2 apply(const Vec2& x) const;
  Mat2 rotation() const;
};

class ConvexPolygon
{
public:
  /// Validates and cleans `vertices` (see file comment). Throws rubble::Error.
  explicit ConvexPolygon(std::vector<Vec2> vertices);

  /// Counter-clockwise vertices, no duplicates, no collinear points.
  const std::vector<Vec2>& vertices() const noexcept { return vertices_; }
  std::size_t n_vertices() const noexcept { return vertices_.size(); }
  const Vec2& vertex(std::size_t i) const { return vertices_[i % vertices_.size()]; }

  double area() const noexcept { return area_; }
  const Vec2& centroid() const noexcept { return centroid_; }
  /// Second moment of area about the centroid: [[Ixx, Ixy], [Ixy, Iyy]] with
  /// Ixx = ∫ (y - yc)^2 dA, Iyy = ∫ (x - xc)^2 dA, Ixy = -∫ (x - xc)(y - yc) dA (inertia sign).
  const Mat2& second_moment() const noexcept { return second_moment_; }
  /// Polar second moment about the centroid, Ixx + Iyy (length^4).
  double polar_moment() const noexcept { return second_moment_.trace(); }
  /// Diameter of the circle with the same area, sqrt(4 A / pi).
  double equivalent_diameter() const noexcept;
  /// Length of the boundary, the sum of the edge lengths from vertex 0 on.
  double perimeter() const noexcept;
  const Box2& bounding_box() const noexcept { return box_; }
  /// Largest distance from the centroid to a vertex.
  double circumradius() const noexcept { return circumradius_; }
  /// Length scale used for relative tolerances: the bounding-box diagonal.
  double length_scale() const noexcept { return box_.diagonal(); }

  /// True if `p` is inside or on the boundary (within kContainsTolerance).
  bool contains(const Vec2& p) const;

  /// The polygon moved by `t` (rotation about the origin, then translation).
  ConvexPolygon transformed(const RigidTransform& t) const;
  /// The polygon translated so that its centroid is at the origin.
  ConvexPolygon centred() const;

private:
  struct Trusted
  {
  };
  /// For vertices that are known to be clean (transforms); computes properties only.
  ConvexPolygon(std::vector<Vec2> vertices, Trusted);
  void compute_properties();

  std::vector<Vec2> vertices_;
  double area_ = 0.0;
  Vec2 centroid_{0.0, 0.0};
  Mat2 second_moment_ = Mat2::Zero();
  Box2 box_;
  double circumradius_ = 0.0;
};

/// 2D cross product a.x * b.y - a.y * b.x.
inline double cross(const Vec2& a, const Vec2& b)
{
  return a.x() * b.y() - a.y() * b.x();
}

} // namespace rubble
