#include "rubble/geometry/convex_polygon.h"

#include "rubble/error.h"
#include "rubble/geometry/tolerances.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rubble
{
using namespace geometry;

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr const char* kWhere = "ConvexPolygon";

std::string point_text(const Vec2& p)
{
  std::ostringstream s;
  s.precision(17);
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

Box2 bounding_box_of(const std::vector<Vec2>& v)
{
  Box2 b{v.front(), v.front()};
  for (const Vec2& p : v)
  {
    b.lower = b.lower.cwiseMin(p);
    b.upper = b.upper.cwiseMax(p);
  }
  return b;
}

/// True if every vertex is within `tol` of the line through the first vertex and the one
/// farthest from it. (A zero shoelace area alone does not say it: a bow-tie has zero area.)
bool all_on_one_line(const std::vector<Vec2>& v, double tol)
{
  std::size_t far = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if ((v[i] - v[0]).squaredNorm() > (v[far] - v[0]).squaredNorm())
      far = i;
  const Vec2 d = v[far] - v[0];
  const double length = d.norm();
  for (const Vec2& p : v)
    if (std::abs(cross(d, p - v[0])) > tol * length)
      return false;
  return true;
}

double signed_area(const std::vector<Vec2>& v)
{
  const Vec2 o = v.front();
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < v.size(); ++i)
    twice += cross(v[i] - o, v[i + 1] - o);
  return 0.5 * twice;
}
} // namespace

Mat2 RigidTransform::rotation() const
{
  const double c = std::cos(angle), s = std::sin(angle);
  Mat2 r;
  r << c, -s, s, c;
  return r;
}

Vec2 RigidTransform::apply(const Vec2& x) const
{
  return rotation() * x + translation;
}

ConvexPolygon::ConvexPolygon(std::vector<Vec2> v)
{
  const std::string fix = "give at least 3 distinct vertices of a strictly convex polygon, "
                          "listed in order around it";
  if (v.size() < 3)
    throw Error("a polygon needs at least 3 vertices, got " + std::to_string(v.size()), fix,
                kWhere);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i].x()) || !std::isfinite(v[i].y()))
      throw Error("vertex " + std::to_string(i) + " is not finite: " + point_text(v[i]), fix,
                  kWhere);

  const double scale = bounding_box_of(v).diagonal();
  if (!(scale > 0.0))
    throw Error("all " + std::to_string(v.size()) + " vertices coincide at " + point_text(v[0]),
                fix, kWhere);

  // 1. Merge duplicates (consecutive, and last against first).
  std::vector<Vec2> clean;
  clean.reserve(v.size());
  const double merge = kDuplicateVertexTolerance * scale;
  for (const Vec2& p : v)
    if (clean.empty() || (p - clean.back()).norm() > merge)
      clean.push_back(p);
  while (clean.size() > 1 && (clean.back() - clean.front()).norm() <= merge)
    clean.pop_back();

  // 2. Area and orientation.
  if (clean.size() >= 3 && all_on_one_line(clean, kMinRelativeArea * scale))
    throw Error("the polygon has (almost) no area: its vertices lie on one line", fix, kWhere);
  if (clean.size() >= 3 && signed_area(clean) < 0.0)
    std::reverse(clean.begin(), clean.end());

  // 3. Collinear vertices, and fold-backs (spikes), until none is left.
  bool changed = true;
  while (changed && clean.size() >= 3)
  {
    changed = false;
    for (std::size_t i = 0; i < clean.size() && clean.size() >= 3; ++i)
    {
      const Vec2& prev = clean[(i + clean.size() - 1) % clean.size()];
      const Vec2& next = clean[(i + 1) % clean.size()];
      const Vec2 e1 = clean[i] - prev, e2 = next - clean[i];
      const double sine = cross(e1, e2) / (e1.norm() * e2.norm());
      if (std::abs(sine) < kCollinearSineTolerance)
      {
        if (e1.dot(e2) < 0.0)
          throw Error("the boundary folds back on itself at vertex " + point_text(clean[i]) +
                          " (the polygon is not convex)",
                      fix, kWhere);
        clean.erase(clean.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  if (clean.size() < 3)
    throw Error("after removing duplicate and collinear vertices only " +
                    std::to_string(clean.size()) + " remain (the points are on one line)",
                fix, kWhere);

  // 4. Strict convexity and single winding.
  double turning = 0.0;
  for (std::size_t i = 0; i < clean.size(); ++i)
  {
    const Vec2& prev = clean[(i + clean.size() - 1) % clean.size()];
    const Vec2& next = clean[(i + 1) % clean.size()];
    const Vec2 e1 = clean[i] - prev, e2 = next - clean[i];
    const double c = cross(e1, e2);
    if (c <= 0.0)
      throw Error("the polygon is not convex: it turns the wrong way at vertex " +
                      point_text(clean[i]),
                  fix, kWhere);
    turning += std::atan2(c, e1.dot(e2));
  }
  // Reason for 1e-6: the turning angle of a simple convex polygon is exactly 2 pi; a polygon
  // that winds twice (a pentagram) has 4 pi. Rounding is ~1e-15 per vertex.
  if (std::abs(turning - 2.0 * kPi) > 1e-6)
    throw Error("the vertices wind " + std::to_string(turning / (2.0 * kPi)) +
                    " times around the polygon (it intersects itself)",
                fix, kWhere);

  const double area = signed_area(clean);
  if (!(area > kMinRelativeArea * scale * scale))
    throw Error("the polygon has (almost) no area: " + std::to_string(area), fix, kWhere);

  vertices_ = std::move(clean);
  compute_properties();
}

ConvexPolygon::ConvexPolygon(std::vector<Vec2> v, Trusted) : vertices_(std::move(v))
{
  compute_properties();
}

void ConvexPolygon::compute_properties()
{
  box_ = bounding_box_of(vertices_);
  // Integrate relative to the box centre: keeps the moments accurate far from the origin.
  const Vec2 o = 0.5 * (box_.lower + box_.upper);
  double a2 = 0.0, cx = 0.0, cy = 0.0, ixx = 0.0, iyy = 0.0, pxy = 0.0;
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vec2 p = vertices_[i] - o, q = vertices_[(i + 1) % n] - o;
    const double c = cross(p, q);
    a2 += c;
    cx += c * (p.x() + q.x());
    cy += c * (p.y() + q.y());
    ixx += c * (p.y() * p.y() + p.y() * q.y() + q.y() * q.y());
    iyy += c * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x());
    pxy += c * (p.x() * q.y() + 2.0 * p.x() * p.y() + 2.0 * q.x() * q.y() + q.x() * p.y());
  }
  area_ = 0.5 * a2;
  const Vec2 c_local{cx / (3.0 * a2), cy / (3.0 * a2)};
  centroid_ = o + c_local;
  const double jxx = ixx / 12.0 - area_ * c_local.y() * c_local.y();
  const double jyy = iyy / 12.0 - area_ * c_local.x() * c_local.x();
  const double jxy = pxy / 24.0 - area_ * c_local.x() * c_local.y();
  second_moment_ << jxx, -jxy, -jxy, jyy;
  circumradius_ = 0.0;
  for (const Vec2& p : vertices_)
    circumradius_ = std::max(circumradius_, (p - centroid_).norm());
}

double ConvexPolygon::equivalent_diameter() const noexcept
{
  return std::sqrt(4.0 * area_ / kPi);
}

double ConvexPolygon::perimeter() const noexcept
{
  double l = 0.0;
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    l += (vertices_[(i + 1) % vertices_.size()] - vertices_[i]).norm();
  return l;
}

bool ConvexPolygon::contains(const Vec2& p) const
{
  const double tol = kContainsTolerance * length_scale();
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vec2& a = vertices_[i];
    const Vec2 e = vertices_[(i + 1) % n] - a;
    if (cross(e, p - a) < -tol * e.norm())
      return false;
  }
  return true;
}

ConvexPolygon ConvexPolygon::transformed(const RigidTransform& t) const
{
  const Mat2 r = t.rotation();
  std::vector<Vec2> moved(vertices_.size());
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    moved[i] = r * vertices_[i] + t.translation;
  return ConvexPolygon(std::move(moved), Trusted{});
}

ConvexPolygon ConvexPolygon::centred() const
{
  return transformed(RigidTransform{0.0, -centroid_});
}

} // namespace rubble
