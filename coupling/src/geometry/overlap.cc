#include "rubble/geometry/overlap.h"

#include "rubble/geometry/tolerances.h"

#include <algorithm>

namespace rubble
{
using namespace geometry;

namespace
{
/// Signed distance of `x` from the directed line a->b, positive on the left (inside of a
/// counter-clockwise edge).
inline double side(const Vec2& a, const Vec2& b, const Vec2& x)
{
  const Vec2 e = b - a;
  return cross(e, x - a) / e.norm();
}

/// Smallest signed distance of `x` from the edge lines of `poly` (shifted by -origin):
/// about 0 on the boundary, positive inside.
double boundary_distance(const std::vector<Vec2>& poly, const Vec2& origin, const Vec2& x)
{
  double d = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i)
    d = std::min(d, side(poly[i] - origin, poly[(i + 1) % n] - origin, x));
  return d;
}

/// Removes consecutive points closer than `tol` (also last against first).
void remove_repeats(std::vector<Vec2>& v, double tol)
{
  std::size_t k = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (k == 0 || (v[i] - v[k - 1]).norm() > tol)
      v[k++] = v[i];
  v.resize(k);
  while (v.size() > 1 && (v.back() - v.front()).norm() <= tol)
    v.pop_back();
}
} // namespace

void intersect(const ConvexPolygon& p, const ConvexPolygon& q, Overlap& out)
{
  out.area = 0.0;
  out.has_chord = false;
  out.polygon.clear();
  out.centroid = 0.5 * (p.centroid() + q.centroid());

  const Box2& bp = p.bounding_box();
  const Box2& bq = q.bounding_box();
  const double scale = std::max(bp.diagonal(), bq.diagonal());
  const double tol = kOnLineTolerance * scale;
  {
    Box2 grown = bp;
    grown.lower.array() -= tol;
    grown.upper.array() += tol;
    if (!grown.overlaps(bq))
      return;
  }

  // Work relative to a local origin, so that results do not depend on where the pair is.
  const Vec2 origin = 0.5 * (bp.lower + bp.upper);
  std::vector<Vec2>& subject = out.polygon;
  std::vector<Vec2>& next = out.scratch;
  subject.clear();
  for (const Vec2& v : p.vertices())
    subject.push_back(v - origin);

  // Sutherland-Hodgman: clip p by each edge line of q. Points within `tol` of a clip line
  // count as inside, so touching boundaries give a degenerate (zero-area) result, not a gap.
  const std::size_t m = q.n_vertices();
  for (std::size_t j = 0; j < m && !subject.empty(); ++j)
  {
    const Vec2 a = q.vertex(j) - origin, b = q.vertex(j + 1) - origin;
    next.clear();
    const std::size_t n = subject.size();
    for (std::size_t i = 0; i < n; ++i)
    {
      const Vec2& s = subject[i];
      const Vec2& e = subject[(i + 1) % n];
      const double ds = side(a, b, s), de = side(a, b, e);
      const bool s_in = ds >= -tol, e_in = de >= -tol;
      if (s_in)
        next.push_back(s);
      if (s_in != e_in)
      {
        // Crossing strictly between the two classifications: ds - de is bounded away from 0.
        const double t = ds / (ds - de);
        next.push_back(s + t * (e - s));
      }
    }
    remove_repeats(next, tol);
    subject.swap(next);
  }

  // Touching points (for the would-be contact point) or a real overlap.
  if (subject.empty())
    return;
  double twice_area = 0.0;
  Vec2 moment{0.0, 0.0};
  const std::size_t k = subject.size();
  for (std::size_t i = 0; i < k; ++i)
  {
    const Vec2& u = subject[i];
    const Vec2& w = subject[(i + 1) % k];
    const double c = cross(u, w);
    twice_area += c;
    moment += c * (u + w);
  }
  const double area = 0.5 * twice_area;
  if (k < 3 || !(area > kOnLineTolerance * scale * scale))
  {
    Vec2 mean{0.0, 0.0};
    for (const Vec2& u : subject)
      mean += u;
    out.centroid = origin + mean / static_cast<double>(k);
    subject.clear();
    return;
  }
  out.area = area;
  out.centroid = origin + moment / (3.0 * twice_area);

  // Crossing points: overlap vertices on both boundaries. Chord: the farthest pair of them.
  std::vector<Vec2>& crossings = out.scratch;
  crossings.clear();
  for (const Vec2& u : subject)
    if (std::abs(boundary_distance(p.vertices(), origin, u)) <= 4.0 * tol &&
        std::abs(boundary_distance(q.vertices(), origin, u)) <= 4.0 * tol)
      crossings.push_back(u);
  double best = 0.0;
  for (std::size_t i = 0; i < crossings.size(); ++i)
    for (std::size_t j = i + 1; j < crossings.size(); ++j)
    {
      const double d = (crossings[j] - crossings[i]).squaredNorm();
      if (d > best)
      {
        best = d;
        out.chord_a = origin + crossings[i];
        out.chord_b = origin + crossings[j];
      }
    }
  out.has_chord = best > tol * tol;

  for (Vec2& u : subject)
    u += origin;
}

} // namespace rubble
