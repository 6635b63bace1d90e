#include "rubble/pile_measures.h"

#include "rubble/error.h"

#include <algorithm>
#include <cmath>

namespace rubble
{

std::vector<ConvexPolygon> arrange_in_column(const std::vector<ConvexPolygon>& shapes, double width,
                                             double floor_y)
{
  double cell = 0.0;
  for (const ConvexPolygon& p : shapes)
    cell = std::max(cell, p.bounding_box().extent().maxCoeff());
  // Reason for the clearance: a gap of 2 % of the extent between neighbours, so that no two
  // particles touch when released.
  cell *= 1.02;
  require(width > cell, "the column is narrower than a particle", "widen the column",
          "arrange_in_column");
  const int per_row = static_cast<int>(width / cell);
  const double pitch = width / per_row;
  std::vector<ConvexPolygon> out;
  out.reserve(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k)
  {
    const int row = static_cast<int>(k) / per_row, col = static_cast<int>(k) % per_row;
    const Vec2 at(-0.5 * width + (col + 0.5) * pitch, floor_y + (row + 0.6) * 1.2 * cell);
    out.push_back(shapes[k].transformed({0.0, at - shapes[k].centroid()}));
  }
  return out;
}

ColumnMeasures measure_column(const std::vector<ConvexPolygon>& shapes, double floor_y,
                              double width)
{
  require(width > 0.0, "the column's width must be positive", "", "measure_column");
  ColumnMeasures m;
  double moment = 0.0;
  for (const ConvexPolygon& p : shapes)
  {
    m.solid_area += p.area();
    moment += p.area() * (p.centroid().y() - floor_y);
    m.top = std::max(m.top, p.bounding_box().upper.y() - floor_y);
  }
  if (m.solid_area > 0.0)
  {
    m.height = 2.0 * moment / m.solid_area;
    m.packing_fraction = m.solid_area / (width * m.height);
  }
  return m;
}

namespace
{
/// Least-squares slope dy/dx of the points (x[k], y[k]); 0 for fewer than 2 points.
double slope(const std::vector<double>& x, const std::vector<double>& y)
{
  const std::size_t n = x.size();
  if (n < 2)
    return 0.0;
  double mx = 0.0, my = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    mx += x[k];
    my += y[k];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  return sxx > 0.0 ? sxy / sxx : 0.0;
}
} // namespace

HeapMeasures measure_heap(const std::vector<ConvexPolygon>& shapes, double floor_y, double bin)
{
  require(bin > 0.0, "the bin width must be positive", "", "measure_heap");
  HeapMeasures h;
  if (shapes.empty())
    return h;
  double x0 = 1e300, x1 = -1e300;
  for (const ConvexPolygon& p : shapes)
  {
    x0 = std::min(x0, p.bounding_box().lower.x());
    x1 = std::max(x1, p.bounding_box().upper.x());
  }
  const std::size_t n = static_cast<std::size_t>((x1 - x0) / bin) + 1;
  std::vector<double> top(n, 0.0);
  for (const ConvexPolygon& p : shapes)
    for (const Vec2& v : p.vertices())
    {
      const std::size_t k = std::min(n - 1, static_cast<std::size_t>((v.x() - x0) / bin));
      top[k] = std::max(top[k], v.y() - floor_y);
    }
  const std::size_t peak =
      static_cast<std::size_t>(std::max_element(top.begin(), top.end()) - top.begin());
  h.height = top[peak];
  std::vector<double> lx, ly, rx, ry;
  for (std::size_t k = 0; k < n; ++k)
  {
    if (top[k] < 0.2 * h.height || top[k] > 0.8 * h.height)
      continue;
    const double x = x0 + (k + 0.5) * bin;
    (k < peak ? lx : rx).push_back(x);
    (k < peak ? ly : ry).push_back(top[k]);
  }
  h.angle_left = std::atan(std::abs(slope(lx, ly)));
  h.angle_right = std::atan(std::abs(slope(rx, ry)));
  h.angle_of_repose = 0.5 * (h.angle_left + h.angle_right);
  return h;
}

} // namespace rubble
