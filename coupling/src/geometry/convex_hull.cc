#include "rubble/geometry/convex_hull.h"

#include <algorithm>
#include <numeric>

namespace rubble
{

void convex_hull(const std::vector<Vec2>& p, std::vector<std::size_t>& hull,
                 std::vector<std::size_t>& order)
{
  hull.clear();
  const std::size_t n = p.size();
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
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
