#include "rubble/geometry/convex_hull.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace rubble
{
namespace
{
/// Points from which the hull first drops those strictly inside the octagon of the extreme
/// points in eight directions (Akl and Toussaint's heuristic). Reason: below it the sort costs
/// less than the filter's pass; the rubber ring's hull of ~8,000 grain vertices every 25 DEM
/// steps was 12 % of a biaxial run, nearly all of it sorting vertices deep inside the sample.
constexpr std::size_t kFilterMin = 64;

/// A point is dropped only if it is farther inside every edge of the octagon than this
/// fraction of the points' extent. Reason: any positive margin is exact in exact arithmetic;
/// this one keeps every point whose side the rounding of a cross product (1e-16 of the
/// extent squared) could get wrong, so that the hull is the same as without the filter.
constexpr double kFilterMargin = 1e-9;

/// Keeps in `order` (the indices 0..n-1) only the points not strictly inside the octagon.
void drop_interior(const std::vector<Vec2>& p, std::vector<std::size_t>& order)
{
  // The eight directions counter-clockwise from +x; their extreme points, in that order, are
  // on the hull and in its order, so they span a convex polygon inside it.
  static const std::array<Vec2, 8> direction = {Vec2(1, 0),  Vec2(1, 1),  Vec2(0, 1),
                                                Vec2(-1, 1), Vec2(-1, 0), Vec2(-1, -1),
                                                Vec2(0, -1), Vec2(1, -1)};
  std::array<std::size_t, 8> extreme{};
  std::array<double, 8> best;
  best.fill(-HUGE_VAL);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t d = 0; d < 8; ++d)
    {
      const double s = direction[d].dot(p[i]);
      if (s > best[d])
      {
        best[d] = s;
        extreme[d] = i;
      }
    }
  if (!std::all_of(best.begin(), best.end(), [](double b) { return std::isfinite(b); }))
    return;
  const double extent = std::max(best[0] + best[4], best[2] + best[6]);
  std::array<Vec2, 8> corner, edge;
  std::array<double, 8> margin;
  std::size_t m = 0;
  for (std::size_t d = 0; d < 8; ++d)
  {
    const Vec2& a = p[extreme[d]];
    const Vec2& b = p[extreme[(d + 1) % 8]];
    if (a == b)
      continue;
    corner[m] = a;
    edge[m] = b - a;
    margin[m] = kFilterMargin * extent * edge[m].norm();
    ++m;
  }
  if (m < 3)
    return;
  std::size_t kept = 0;
  for (std::size_t i : order)
  {
    bool inside = true;
    for (std::size_t k = 0; k < m && inside; ++k)
      inside = cross(edge[k], p[i] - corner[k]) > margin[k];
    if (!inside)
      order[kept++] = i;
  }
  order.resize(kept);
}
} // namespace

void convex_hull(const std::vector<Vec2>& p, std::vector<std::size_t>& hull,
                 std::vector<std::size_t>& order)
{
  hull.clear();
  order.resize(p.size());
  std::iota(order.begin(), order.end(), 0);
  if (p.size() >= kFilterMin)
    drop_interior(p, order);
  const std::size_t n = order.size();
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b)
            { return p[a].x() != p[b].x() ? p[a].x() < p[b].x() : p[a].y() < p[b].y(); });
  if (n < 3)
  {
    hull.assign(order.begin(), order.end());
    return;
  }
  auto turn = [&](std::size_t o, std::size_t a, std::size_t b)
  { return cross(p[a] - p[o], p[b] - p[o]); };
  hull.resize(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) // lower hull
  {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], order[i]) <= 0.0)
      --k;
    hull[k++] = order[i];
  }
  for (std::size_t i = n - 1, lower = k + 1; i-- > 0;) // upper hull
  {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], order[i]) <= 0.0)
      --k;
    hull[k++] = order[i];
  }
  hull.resize(k - 1); // the last point is the first
  // Start at the lowest, then leftmost point.
  const auto lowest =
      std::min_element(hull.begin(), hull.end(),
                       [&](std::size_t a, std::size_t b) {
                         return p[a].y() != p[b].y() ? p[a].y() < p[b].y() : p[a].x() < p[b].x();
                       });
  std::rotate(hull.begin(), lowest, hull.end());
}

double hull_area(const std::vector<Vec2>& p, const std::vector<std::size_t>& hull)
{
  if (hull.size() < 3)
    return 0.0;
  const Vec2 o = p[hull[0]];
  double twice = 0.0;
  for (std::size_t k = 1; k + 1 < hull.size(); ++k)
    twice += cross(p[hull[k]] - o, p[hull[k + 1]] - o);
  return 0.5 * twice;
}

} // namespace rubble
