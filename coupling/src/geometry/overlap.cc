#include "rubble/geometry/overlap.h"

#include "rubble/geometry/tolerances.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble
{
using namespace geometry;

namespace
{
constexpr unsigned char kOnP = 1, kOnQ = 2, kShared = kOnP | kOnQ;

/// Removes consecutive points closer than `tol` (also last against first), keeping the edge
/// tag of the point that stays. Returns the new number of points.
std::size_t remove_repeats(Vec2* v, unsigned char* flag, std::size_t n, double tol)
{
  const double tol2 = tol * tol;
  // Most polygons have no repeat: find the first one before moving anything.
  std::size_t first = 1;
  while (first < n && (v[first] - v[first - 1]).squaredNorm() > tol2)
    ++first;
  if (first >= n && (n < 2 || (v[n - 1] - v[0]).squaredNorm() > tol2))
    return n;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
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
  while (k > 1 && (v[k - 1] - v[0]).squaredNorm() <= tol2)
    --k;
  return k;
}
} // namespace

void intersect(const PolygonView& p, const PolygonView& q, Overlap& out)
{
  out.area = 0.0;
  out.has_chord = false;
  out.polygon.clear();
  out.centroid = 0.5 * (p.centroid + q.centroid);
  out.chord_a = out.chord_b = out.centroid;

  const Box2& bp = p.box;
  const Box2& bq = q.box;
  const double scale = std::max(bp.diagonal(), bq.diagonal());
  const double tol = kOnLineTolerance * scale;
  if (bp.lower.x() > bq.upper.x() + tol || bq.lower.x() > bp.upper.x() + tol ||
      bp.lower.y() > bq.upper.y() + tol || bq.lower.y() > bp.upper.y() + tol)
    return;
  // Separating axis along the line of centres: a cheap test (no clipping) that rejects most
  // pairs of nearby but separate polygons, as a broad phase hands them over. Only gaps wider
  // than the tolerance are rejected, so that the result is the same as without the test.
  {
    const Vec2 d = q.centroid - p.centroid;
    const double length = d.norm();
    if (length > 0.0)
    {
      const Vec2 u = d / length;
      double p_max = -std::numeric_limits<double>::infinity();
      double q_min = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < p.n; ++i)
        p_max = std::max(p_max, u.dot(p.vertices[i] - p.centroid));
      for (std::size_t i = 0; i < q.n; ++i)
        q_min = std::min(q_min, u.dot(q.vertices[i] - p.centroid));
      if (q_min - p_max > tol)
        return;
    }
  }

  // Work relative to a local origin, so that results do not depend on where the pair is.
  const Vec2 origin = 0.5 * (bp.lower + bp.upper);
  // Clipping a convex polygon by a line adds at most one vertex: n + m + 1 bounds every
  // stage. The buffers are sized once and filled by index (this is the DEM's inner loop).
  const std::size_t cap = p.n + q.n + 1;
  std::vector<Vec2>& subject_buffer = out.polygon;
  std::vector<Vec2>& next_buffer = out.scratch;
  // Tag of edge i -> i+1: on p's boundary, on q's, or on both (a shared stretch).
  std::vector<unsigned char>& flag_buffer = out.edge_tag;
  std::vector<unsigned char>& next_flag_buffer = out.scratch_flags;
  if (subject_buffer.size() < cap)
  {
    subject_buffer.resize(cap);
    next_buffer.resize(cap);
    flag_buffer.resize(cap);
    next_flag_buffer.resize(cap);
  }
  Vec2* subject = subject_buffer.data();
  Vec2* next = next_buffer.data();
  unsigned char* flag = flag_buffer.data();
  unsigned char* next_flag = next_flag_buffer.data();
  std::size_t n = p.n;
  for (std::size_t i = 0; i < n; ++i)
  {
    subject[i] = p.vertices[i] - origin;
    flag[i] = kOnP;
  }

  // Sutherland-Hodgman: clip p by each edge line of q. Points within `tol` of a clip line
  // count as inside, so touching boundaries give a degenerate (zero-area) result, not a gap.
  const std::size_t m = q.n;
  bool cleaned = false; // has remove_repeats run on the subject yet?
  for (std::size_t j = 0; j < m && n > 0; ++j)
  {
    const Vec2& qj = q.vertices[j];
    const Vec2& qk = q.vertices[j + 1 == m ? 0 : j + 1];
    const Vec2 a = qj - origin;
    const Vec2 edge = qk - qj;
    const double band = tol * edge.norm(); // tolerance on the unnormalised cross product
    // A clip line with every point strictly beyond its band leaves the subject as it is (the
    // pass below would copy it unchanged, with no edge along the line): skip the copy. Most
    // of q's edges are such lines for a small overlap. The pass's repeat removal is
    // idempotent, so it is needed only if no pass has run yet.
    bool all_inside = true;
    for (std::size_t i = 0; i < n && all_inside; ++i)
      all_inside = cross(edge, subject[i] - a) > band;
    if (all_inside)
    {
      if (!cleaned)
        n = remove_repeats(subject, flag, n, tol);
      cleaned = true;
      continue;
    }
    cleaned = true;
    std::size_t count = 0;
    double ds = cross(edge, subject[0] - a);
    for (std::size_t i = 0; i < n; ++i)
    {
      const Vec2& s = subject[i];
      const Vec2& e = subject[i + 1 == n ? 0 : i + 1];
      const double de = cross(edge, e - a);
      const bool s_in = ds >= -band, e_in = de >= -band;
      if (s_in)
      {
        next[count] = s;
        // An edge that lies along the clip line is on q's boundary too.
        const bool along = std::abs(ds) <= band && std::abs(de) <= band;
        next_flag[count] = along ? static_cast<unsigned char>(flag[i] | kOnQ) : flag[i];
        ++count;
      }
      if (s_in != e_in)
      {
        // The crossing with the clip line. ds - de is bounded away from 0 (one is inside the
        // band, the other beyond it); t leaves [0, 1] only when the point inside the band is
        // on the far side of the line, and then the crossing is that point itself.
        const double t = std::clamp(ds / (ds - de), 0.0, 1.0);
        next[count] = s + t * (e - s);
        // Leaving: the edge from here runs along q's clip line. Entering: the rest of s->e.
        next_flag[count] = s_in ? kOnQ : flag[i];
        ++count;
      }
      ds = de;
    }
    n = remove_repeats(next, next_flag, count, tol);
    std::swap(subject, next);
    std::swap(flag, next_flag);
  }
  // The result lives in whichever buffer the last swap left it in; move it to out.polygon
  // (and the tags to out.edge_tag) so that the rest reads one place.
  if (subject != subject_buffer.data())
  {
    std::copy(subject, subject + n, subject_buffer.data());
    std::copy(flag, flag + n, flag_buffer.data());
  }
  subject_buffer.resize(n);

  std::vector<Vec2>& poly = out.polygon;
  const std::vector<unsigned char>& tags = out.edge_tag;
  if (poly.empty())
    return;
  double twice_area = 0.0;
  Vec2 moment{0.0, 0.0};
  const std::size_t k = poly.size();
  for (std::size_t i = 0; i < k; ++i)
  {
    const Vec2& u = poly[i];
    const Vec2& w = poly[i + 1 == k ? 0 : i + 1];
    const double c = cross(u, w);
    twice_area += c;
    moment += c * (u + w);
  }
  const double area = 0.5 * twice_area;
  if (k < 3 || !(area > kOnLineTolerance * scale * scale))
  {
    // Touching only: the mean of the touching points is the would-be contact point.
    Vec2 mean{0.0, 0.0};
    for (const Vec2& u : poly)
      mean += u;
    out.centroid = origin + mean / static_cast<double>(k);
    poly.clear();
    return;
  }
  out.area = area;
  out.centroid = origin + moment / (3.0 * twice_area);

  // Crossing points: between a run of edges on p only and a run on q only. A shared
  // stretch between the two runs puts the crossing at its middle.
  std::vector<Vec2>& crossings = out.scratch;
  crossings.clear();
  std::size_t start = k;
  for (std::size_t i = 0; i < k && start == k; ++i)
    if (tags[i] != kShared)
      start = i;
  if (start < k)
  {
    unsigned char last = tags[start];
    std::size_t run = k; // first vertex of the current shared run, or k
    for (std::size_t step = 1; step <= k; ++step)
    {
      const std::size_t i = (start + step) % k;
      if (tags[i] == kShared)
      {
        if (run == k)
          run = i;
        continue;
      }
      if (tags[i] != last)
        crossings.push_back(run == k ? poly[i] : Vec2(0.5 * (poly[run] + poly[i])));
      last = tags[i];
      run = k;
    }
  }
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
  if (!out.has_chord)
    out.chord_a = out.chord_b = out.centroid;

  for (Vec2& u : poly)
    u += origin;
}

namespace
{
/// The gap beyond edge k of `a` (from vertex k to k + 1) of the vertices of `b`.
double gap_beyond(const PolygonView& a, const PolygonView& b, std::size_t k)
{
  const Vec2& from = a.vertices[k];
  const Vec2 edge = a.vertices[k + 1 == a.n ? 0 : k + 1] - from;
  // Counter-clockwise: the inside is to the left, where cross(edge, v - from) > 0.
  double nearest = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < b.n; ++i)
    nearest = std::max(nearest, cross(edge, b.vertices[i] - from));
  return -nearest / edge.norm();
}
} // namespace

double edge_gap(const PolygonView& p, const PolygonView& q, std::size_t edge)
{
  return edge < p.n ? gap_beyond(p, q, edge) : gap_beyond(q, p, edge - p.n);
}

EdgeGap widest_edge_gap(const PolygonView& p, const PolygonView& q)
{
  EdgeGap best{0, -std::numeric_limits<double>::infinity()};
  for (std::size_t k = 0; k < p.n + q.n; ++k)
  {
    const double g = edge_gap(p, q, k);
    if (g > best.gap)
      best = {k, g};
  }
  return best;
}

} // namespace rubble
