#include "rubble/geometry/split.h"

#include "rubble/error.h"
#include "rubble/geometry/tolerances.h"

namespace rubble
{
using namespace geometry;

const char* to_string(SplitStatus s)
{
  switch (s)
  {
  case SplitStatus::split:
    return "split";
  case SplitStatus::misses:
    return "misses";
  case SplitStatus::grazes:
    return "grazes";
  case SplitStatus::sliver_rejected:
    return "sliver_rejected";
  }
  return "?";
}

SplitResult split(const ConvexPolygon& polygon, const Vec2& a, const Vec2& b,
                  double min_area_fraction)
{
  require(min_area_fraction >= 0.0 && min_area_fraction < 0.5,
          "minimum area fraction " + std::to_string(min_area_fraction) + " is outside [0, 0.5)",
          "choose a fraction such as 0.01", "split");
  const Vec2 dir = b - a;
  require(dir.norm() > 0.0 && std::isfinite(dir.norm()),
          "the split line needs two distinct, finite points", "", "split");

  SplitResult result;
  const std::vector<Vec2>& v = polygon.vertices();
  const std::size_t n = v.size();
  // Relative to the centroid: the cut is independent of where the particle is.
  const Vec2 o = polygon.centroid();
  const Vec2 a_local = a - o;
  const Vec2 unit = dir / dir.norm();
  const double tol = kOnLineTolerance * polygon.length_scale();

  std::vector<double> d(n);
  std::vector<int> s(n);
  bool any_left = false, any_right = false, any_on = false;
  for (std::size_t i = 0; i < n; ++i)
  {
    d[i] = cross(unit, v[i] - o - a_local);
    s[i] = d[i] > tol ? 1 : (d[i] < -tol ? -1 : 0);
    any_left |= s[i] > 0;
    any_right |= s[i] < 0;
    any_on |= s[i] == 0;
  }
  if (!any_left || !any_right)
  {
    result.status = any_on ? SplitStatus::grazes : SplitStatus::misses;
    return result;
  }

  std::vector<Vec2> left, right;
  left.reserve(n + 2);
  right.reserve(n + 2);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t j = (i + 1) % n;
    const Vec2 p = v[i] - o;
    if (s[i] >= 0)
      left.push_back(p);
    if (s[i] <= 0)
      right.push_back(p);
    if (s[i] * s[j] < 0)
    {
      // One point, shared bit for bit by both pieces, so that their areas add up.
      const double t = d[i] / (d[i] - d[j]);
      const Vec2 x = p + t * ((v[j] - o) - p);
      left.push_back(x);
      right.push_back(x);
    }
  }
  for (Vec2& p : left)
    p += o;
  for (Vec2& p : right)
    p += o;

  try
  {
    ConvexPolygon l(std::move(left)), r(std::move(right));
    result.smaller_area_fraction = std::min(l.area(), r.area()) / polygon.area();
    if (result.smaller_area_fraction < min_area_fraction)
    {
      result.status = SplitStatus::sliver_rejected;
      return result;
    }
    result.status = SplitStatus::split;
    result.left.emplace(std::move(l));
    result.right.emplace(std::move(r));
  }
  catch (const Error&)
  {
    // A piece too thin to be a valid polygon is a sliver, whatever the requested fraction.
    result.status = SplitStatus::sliver_rejected;
  }
  return result;
}

} // namespace rubble
