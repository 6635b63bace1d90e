#include "rubble/geometry/overlap.h"

#include "rubble/geometry/tolerances.h"

#include <algorithm>
#include <cmath>

namespace rubble
{
using namespace geometry;

namespace
{
/// Removes consecutive points closer than `tol` (also last against first), keeping the edge
/// tag of the point that stays.
void remove_repeats(std::vector<Vec2>& v, std::vector<unsigned char>& flag, double tol)
{
  const double tol2 = tol * tol;
  std::size_t k = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    if (k > 0 && (v[i] - v[k - 1]).squaredNorm() <= tol2)
    {
      // v[k-1]'s outgoing edge collapsed: the edge leaving the merged point is v[i]'s.
      flag[k - 1] = flag[i];
      continue;
    }
    v[k] = v[i];
    flag[k] = flag[i];
    ++k;
  }
  v.resize(k);
  flag.resize(k);
  while (v.size() > 1 && (v.back() - v.front()).squaredNorm() <= tol2)
  {
    v.pop_back();
    flag.pop_back();
  }
}
} // namespace

void intersect(const PolygonView& p, const PolygonView& q, Overlap& out)
{
  out.area = 0.0;
  out.has_chord = false;
  out.polygon.clear();
  out.centroid = 0.5 * (p.centroid + q.centroid);

  const Box2& bp = p.box;
  const Box2& bq = q.box;
  const double scale = std::max(bp.diagonal(), bq.diagonal());
  const double tol = kOnLineTolerance * scale;
  if (bp.lower.x() > bq.upper.x() + tol || bq.lower.x() > bp.upper.x() + tol ||
      bp.lower.y() > bq.upper.y() + tol || bq.lower.y() > bp.upper.y() + tol)
    return;

  // Work relative to a local origin, so that results do not depend on where the pair is.
  const Vec2 origin = 0.5 * (bp.lower + bp.upper);
  std::vector<Vec2>& subject = out.polygon;
  std::vector<Vec2>& next = out.scratch;
  std::vector<unsigned char>& flag = out.edge_on_p; // edge i -> i+1 lies on p's boundary
  std::vector<unsigned char>& next_flag = out.scratch_flags;
  subject.clear();
  flag.clear();
  for (std::size_t i = 0; i < p.n; ++i)
  {
    subject.push_back(p.vertices[i] - origin);
    flag.push_back(1);
  }

  // Sutherland-Hodgman: clip p by each edge line of q. Points within `tol` of a clip line
  // count as inside, so touching boundaries give a degenerate (zero-area) result, not a gap.
  const std::size_t m = q.n;
  for (std::size_t j = 0; j < m && !subject.empty(); ++j)
  {
    const Vec2& qj = q.vertices[j];
    const Vec2& qk = q.vertices[j + 1 == m ? 0 : j + 1];
    const Vec2 a = qj - origin;
    const Vec2 edge = qk - qj;
    const double band = tol * edge.norm(); // tolerance on the unnormalised cross product
    next.clear();
    next_flag.clear();
    const std::size_t n = subject.size();
    double ds = cross(edge, subject[0] - a);
    for (std::size_t i = 0; i < n; ++i)
    {
      const Vec2& s = subject[i];
      const Vec2& e = subject[i + 1 == n ? 0 : i + 1];
      const double de = cross(edge, e - a);
      const bool s_in = ds >= -band, e_in = de >= -band;
      if (s_in)
      {
        next.push_back(s);
        next_flag.push_back(flag[i]);
      }
      if (s_in != e_in)
      {
        // Crossing strictly between the two classifications: ds - de is bounded away from 0.
        const double t = ds / (ds - de);
        next.push_back(s + t * (e - s));
        // Leaving: the edge from here runs along q's clip line. Entering: the rest of s->e.
        next_flag.push_back(s_in ? 0 : flag[i]);
      }
      ds = de;
    }
    remove_repeats(next, next_flag, tol);
    subject.swap(next);
    flag.swap(next_flag);
  }

  if (subject.empty())
    return;
  double twice_area = 0.0;
  Vec2 moment{0.0, 0.0};
  const std::size_t k = subject.size();
  for (std::size_t i = 0; i < k; ++i)
  {
    const Vec2& u = subject[i];
    const Vec2& w = subject[i + 1 == k ? 0 : i + 1];
    const double c = cross(u, w);
    twice_area += c;
    moment += c * (u + w);
  }
  const double area = 0.5 * twice_area;
  if (k < 3 || !(area > kOnLineTolerance * scale * scale))
  {
    // Touching only: the mean of the touching points is the would-be contact point.
    Vec2 mean{0.0, 0.0};
    for (const Vec2& u : subject)
      mean += u;
    out.centroid = origin + mean / static_cast<double>(k);
    subject.clear();
    return;
  }
  out.area = area;
  out.centroid = origin + moment / (3.0 * twice_area);

  // Crossing points: where the boundary tag changes. Chord: the farthest pair of them.
  double best = 0.0;
  for (std::size_t i = 0; i < k; ++i)
  {
    if (flag[i] == flag[(i + k - 1) % k])
      continue;
    for (std::size_t j = i + 1; j < k; ++j)
    {
      if (flag[j] == flag[j - 1])
        continue;
      const double d = (subject[j] - subject[i]).squaredNorm();
      if (d > best)
      {
        best = d;
        out.chord_a = origin + subject[i];
        out.chord_b = origin + subject[j];
      }
    }
  }
  out.has_chord = best > tol * tol;

  for (Vec2& u : subject)
    u += origin;
}

} // namespace rubble
