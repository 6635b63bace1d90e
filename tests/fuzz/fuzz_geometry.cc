// libFuzzer target: the shared geometry (random vertex arrays -> ConvexPolygon, overlap of two
// polygons, split along a line). Any of these is a finding: a crash or sanitizer report, an
// exception other than a rubble::Error from ConvexPolygon's validation, a NaN, an overlap that
// depends on the order of its polygons or is larger than either, a split whose pieces' areas
// do not add up to the parent's. Built and run by scripts/fuzz (Debian's clang-14).
//
// Input: byte 0 the number of points of the first polygon (3..34), byte 1 of the second, byte
// 2 a length scale 10^(k - 8) (k = 0..15: from 1e-8 to 1e7, so relative tolerances are
// exercised at every size), then pairs of 16-bit coordinates in [-1, 1) x scale for the
// polygons' points (each polygon is the convex hull of its points), then the split line's two
// points the same way. Missing bytes read as 0.
#include "fuzz_input.h"
#include "rubble/error.h"
#include "rubble/geometry/convex_hull.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/overlap.h"
#include "rubble/geometry/split.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

namespace
{
/// Relative tolerance of the fuzzer's area checks (1e-9 of the larger area). Reason: the
/// geometry promises 1e-12 on ordinary polygons (tests/geometry); on the fuzzer's extreme
/// inputs (slivers at the 1e-10 area limit, vertices 2^-15 apart on a 1e7 scale) the bands of
/// kOnLineTolerance can move up to about 1e-11 of an area; a real defect (a lost piece, a
/// wrong edge) is of the order of the area itself.
constexpr double kAreaTolerance = 1e-9;

using rubble::fuzz::Bytes;
using rubble::fuzz::finding;

std::optional<rubble::ConvexPolygon> polygon(Bytes& in, unsigned n, double scale)
{
  std::vector<rubble::Vec2> points;
  for (unsigned k = 0; k < n; ++k)
  {
    const double x = in.coordinate(scale);
    points.emplace_back(x, in.coordinate(scale));
  }
  std::vector<std::size_t> hull, order;
  rubble::convex_hull(points, hull, order);
  std::vector<rubble::Vec2> vertices;
  for (std::size_t i : hull)
    vertices.push_back(points[i]);
  try
  {
    // Alternately the hull and the raw points (in their given order, often not convex): the
    // validation must refuse what it cannot make a polygon of, with a rubble::Error.
    return rubble::ConvexPolygon(n % 2 ? points : vertices);
  }
  catch (const rubble::Error&)
  {
    return std::nullopt;
  }
}

void check_polygon(const rubble::ConvexPolygon& p)
{
  if (!(p.area() > 0.0) || !std::isfinite(p.area()))
    finding("a polygon's area is not positive and finite", p.area(), 0.0);
  if (!p.centroid().allFinite() || !p.contains(p.centroid()))
    finding("a polygon's centroid is not finite or not inside it", p.centroid().x(),
            p.centroid().y());
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  Bytes in{data, size};
  const unsigned n1 = 3 + in.byte() % 32, n2 = 3 + in.byte() % 32;
  const double scale = std::pow(10.0, static_cast<double>(in.byte() % 16) - 8.0);
  const std::optional<rubble::ConvexPolygon> p = polygon(in, n1, scale);
  const std::optional<rubble::ConvexPolygon> q = polygon(in, n2, scale);
  if (p)
    check_polygon(*p);
  if (q)
    check_polygon(*q);

  if (p && q)
  {
    const rubble::Overlap pq = rubble::intersect(*p, *q), qp = rubble::intersect(*q, *p);
    const double larger = std::max(p->area(), q->area());
    if (!std::isfinite(pq.area) || !pq.centroid.allFinite() || !pq.chord_a.allFinite() ||
        !pq.chord_b.allFinite())
      finding("an overlap is not finite", pq.area, pq.centroid.x());
    if (std::abs(pq.area - qp.area) > kAreaTolerance * larger)
      finding("the overlap area depends on the order of the polygons", pq.area, qp.area);
    if (pq.area > std::min(p->area(), q->area()) + kAreaTolerance * larger || pq.area < 0.0)
      finding("the overlap is larger than a polygon", pq.area, std::min(p->area(), q->area()));
    if (pq.overlapping() != pq.polygon.size() >= 3)
      finding("an overlap's area and polygon disagree", pq.area,
              static_cast<double>(pq.polygon.size()));
  }

  if (p)
  {
    const double ax = in.coordinate(scale), ay = in.coordinate(scale);
    const double bx = in.coordinate(scale), by = in.coordinate(scale);
    const rubble::Vec2 a(ax, ay), b(bx, by);
    if (a == b)
      return 0;
    const double min_fraction = static_cast<double>(in.byte() % 50) / 100.0;
    const rubble::SplitResult s = rubble::split(*p, a, b, min_fraction);
    if (s.status == rubble::SplitStatus::split)
    {
      if (!s.left || !s.right)
        finding("a split without its two pieces", 0.0, 0.0);
      check_polygon(*s.left);
      check_polygon(*s.right);
      const double sum = s.left->area() + s.right->area();
      if (std::abs(sum - p->area()) > kAreaTolerance * p->area())
        finding("the pieces' areas do not add up to the parent's", sum, p->area());
      if (std::min(s.left->area(), s.right->area()) <
          min_fraction * p->area() * (1 - kAreaTolerance))
        finding("a piece below the minimum fraction was made", s.smaller_area_fraction,
                min_fraction);
      // The same line the other way round gives the same two pieces, swapped.
      const rubble::SplitResult r = rubble::split(*p, b, a, min_fraction);
      if (r.status != rubble::SplitStatus::split ||
          std::abs(r.left->area() - s.right->area()) > kAreaTolerance * p->area())
        finding("a split depends on the direction of its line", r.left ? r.left->area() : -1.0,
                s.right->area());
    }
    else if (s.left || s.right)
      finding("a split that did not split returned a piece", 0.0, 0.0);
  }
  return 0;
}
