#include "rubble/geometry/particle_generator.h"

#include "rubble/error.h"
#include "rubble/geometry/overlap.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace rubble
{
namespace
{
constexpr double kPi = 3.14159265358979323846;

std::string mm(double metres)
{
  std::ostringstream s;
  s << metres * 1e3 << " mm";
  return s.str();
}
} // namespace

void validate_grading(const std::vector<GradingPoint>& g)
{
  const std::string where = "particles.grading";
  const std::string fix = "list points from the finest (passing 0 %) to the coarsest "
                          "(passing 100 %), diameters increasing";
  if (g.size() < 2)
    throw Error("a grading curve needs at least 2 points, got " + std::to_string(g.size()), fix,
                where);
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    const std::string at = "point " + std::to_string(i + 1);
    if (!(g[i].diameter > 0.0) || !std::isfinite(g[i].diameter))
      throw Error(at + " has a non-positive diameter", fix, where);
    if (!(g[i].passing >= 0.0 && g[i].passing <= 1.0))
      throw Error(at + " has passing outside 0..100 %", fix, where);
    if (i > 0 && !(g[i].diameter > g[i - 1].diameter))
      throw Error(at + " (" + mm(g[i].diameter) + ") is not coarser than the point before it", fix,
                  where);
    if (i > 0 && g[i].passing < g[i - 1].passing)
      throw Error(at + " has less passing than the point before it", fix, where);
  }
  if (g.front().passing != 0.0)
    throw Error("the first point must have 0 % passing (it is the smallest size)", fix, where);
  if (g.back().passing != 1.0)
    throw Error("the last point must have 100 % passing (it is the largest size)", fix, where);
}

double mass_passing(const std::vector<ConvexPolygon>& particles, double diameter)
{
  double finer = 0.0, total = 0.0;
  for (const ConvexPolygon& p : particles)
  {
    total += p.area();
    if (p.equivalent_diameter() <= diameter)
      finer += p.area();
  }
  return total > 0.0 ? finer / total : 0.0;
}

std::vector<double> sample_diameters(const std::vector<GradingPoint>& g, int count, Random& random)
{
  validate_grading(g);
  require(count >= 1, "the particle count must be at least 1", "", "particles.count");
  // Number weight of each segment: mass density m = dF/dd is constant on it, and the number
  // density is m / d^2 (mass ~ area ~ d^2 in 2D).
  const std::size_t n_seg = g.size() - 1;
  std::vector<double> w(n_seg);
  for (std::size_t i = 0; i < n_seg; ++i)
  {
    const double m = (g[i + 1].passing - g[i].passing) / (g[i + 1].diameter - g[i].diameter);
    w[i] = m * (1.0 / g[i].diameter - 1.0 / g[i + 1].diameter);
  }
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  std::vector<double> d(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k)
  {
    double u = (k + random.uniform()) / count * total;
    std::size_t i = 0;
    while (i + 1 < n_seg && (w[i] == 0.0 || u > w[i]))
    {
      u -= w[i];
      ++i;
    }
    const double v = std::clamp(w[i] > 0.0 ? u / w[i] : 0.0, 0.0, 1.0);
    const double inv = 1.0 / g[i].diameter - v * (1.0 / g[i].diameter - 1.0 / g[i + 1].diameter);
    d[static_cast<std::size_t>(k)] = 1.0 / inv;
  }
  return d;
}

ConvexPolygon make_ellipse_polygon(int edges, double aspect_ratio, double jitter, Random& random)
{
  require(edges >= 3, "a particle needs at least 3 edges", "", "particles.edges_min");
  require(aspect_ratio >= 1.0, "the aspect ratio must be at least 1", "",
          "particles.aspect_ratio_min");
  require(jitter >= 0.0 && jitter < 1.0, "the angular jitter must be in [0, 1)", "",
          "particles.angular_jitter");
  const double sector = 2.0 * kPi / edges;
  std::vector<Vec2> v(static_cast<std::size_t>(edges));
  for (int i = 0; i < edges; ++i)
  {
    const double theta = sector * (i + jitter * (random.uniform() - 0.5));
    v[static_cast<std::size_t>(i)] = Vec2(aspect_ratio * std::cos(theta), std::sin(theta));
  }
  return ConvexPolygon(std::move(v));
}

std::vector<ConvexPolygon> make_shape_types(const ShapeDef& def, Random& random)
{
  require(def.n_types >= 1, "at least one particle type is needed", "", "particles.shape_types");
  require(def.edges_max >= def.edges_min, "edges_max is smaller than edges_min", "",
          "particles.edges_max");
  require(def.aspect_ratio_max >= def.aspect_ratio_min,
          "aspect_ratio_max is smaller than aspect_ratio_min", "", "particles.aspect_ratio_max");
  std::vector<ConvexPolygon> types;
  types.reserve(static_cast<std::size_t>(def.n_types));
  for (int t = 0; t < def.n_types; ++t)
  {
    const int edges = random.integer(def.edges_min, def.edges_max);
    const double aspect = random.uniform(def.aspect_ratio_min, def.aspect_ratio_max);
    const ConvexPolygon raw = make_ellipse_polygon(edges, aspect, def.angular_jitter, random);
    // Unit area, centroid at the origin.
    const double s = 1.0 / std::sqrt(raw.area());
    std::vector<Vec2> v;
    for (const Vec2& p : raw.vertices())
      v.push_back(s * (p - raw.centroid()));
    types.emplace_back(std::move(v));
  }
  return types;
}

Assembly generate_assembly(const std::vector<ConvexPolygon>& types,
                           const std::vector<double>& diameters, const PlacementDef& placement,
                           Random& random)
{
  require(!types.empty(), "no particle types to generate from");
  const std::size_t n = diameters.size();

  // Shapes: a type, a size and an orientation for each particle, largest first.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diameters[a] > diameters[b]; });
  Assembly out;
  std::vector<ConvexPolygon> shapes;
  shapes.reserve(n);
  double solid = 0.0, r_max = 0.0;
  for (std::size_t k : order)
  {
    const int t = random.integer(0, static_cast<int>(types.size()) - 1);
    const double scale = diameters[k] * std::sqrt(kPi / 4.0);
    std::vector<Vec2> v;
    for (const Vec2& p : types[static_cast<std::size_t>(t)].vertices())
      v.push_back(scale * p);
    shapes.push_back(ConvexPolygon(std::move(v))
                         .transformed(RigidTransform{random.uniform(0.0, 2.0 * kPi), {0, 0}}));
    out.type.push_back(t);
    solid += shapes.back().area();
    r_max = std::max(r_max, shapes.back().circumradius());
  }

  double diameter = placement.region_diameter;
  if (diameter <= 0.0)
  {
    require(placement.solid_fraction > 0.0 && placement.solid_fraction < 1.0,
            "the placement solid fraction must be in (0, 1)", "", "particles.solid_fraction");
    diameter = 2.0 * std::sqrt(solid / (kPi * placement.solid_fraction));
  }
  out.region_diameter = diameter;
  const double radius = 0.5 * diameter;
  require(radius > r_max,
          "the placement region (diameter " + mm(diameter) + ") is smaller than a particle",
          "set a larger particles.region_diameter_m, or 0 to size it from the solid fraction",
          "particles.region_diameter_m");

  // Uniform grid over the region's bounding square; a cell holds the particles whose
  // centroid lies in it. Any two overlapping particles are at most 2 r_max apart.
  const double h = 2.0 * r_max;
  const int nc = static_cast<int>(std::ceil(diameter / h)) + 1;
  const Vec2 lower = placement.centre - Vec2(radius, radius);
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nc * nc));
  auto cell_of = [&](const Vec2& p)
  {
    const int i = std::clamp(static_cast<int>((p.x() - lower.x()) / h), 0, nc - 1);
    const int j = std::clamp(static_cast<int>((p.y() - lower.y()) / h), 0, nc - 1);
    return std::pair<int, int>(i, j);
  };

  out.particles.reserve(n);
  Overlap overlap;
  for (std::size_t k = 0; k < n; ++k)
  {
    const ConvexPolygon& shape = shapes[k];
    const double reach = radius - shape.circumradius();
    bool placed = false;
    for (int attempt = 0; attempt < placement.max_attempts && !placed; ++attempt)
    {
      ++out.attempts;
      const double r = reach * std::sqrt(random.uniform());
      const double phi = random.uniform(0.0, 2.0 * kPi);
      const Vec2 at = placement.centre + r * Vec2(std::cos(phi), std::sin(phi));
      const auto [ci, cj] = cell_of(at);
      bool free = true;
      for (int i = std::max(0, ci - 1); i <= std::min(nc - 1, ci + 1) && free; ++i)
        for (int j = std::max(0, cj - 1); j <= std::min(nc - 1, cj + 1) && free; ++j)
          for (int other : cells[static_cast<std::size_t>(i * nc + j)])
          {
            const ConvexPolygon& o = out.particles[static_cast<std::size_t>(other)];
            if ((o.centroid() - at).norm() >= o.circumradius() + shape.circumradius())
              continue;
            intersect(o, shape.transformed(RigidTransform{0.0, at}), overlap);
            if (overlap.overlapping())
            {
              free = false;
              break;
            }
          }
      if (free)
      {
        out.particles.push_back(shape.transformed(RigidTransform{0.0, at}));
        const auto [i, j] = cell_of(at);
        cells[static_cast<std::size_t>(i * nc + j)].push_back(static_cast<int>(k));
        placed = true;
      }
    }
    if (!placed)
      throw Error("could not place particle " + std::to_string(k + 1) + " of " + std::to_string(n) +
                      " (" + mm(shape.equivalent_diameter()) + ") without overlap after " +
                      std::to_string(placement.max_attempts) + " attempts",
                  "lower particles.solid_fraction, or set a larger particles.region_diameter_m",
                  "particles");
  }
  return out;
}

} // namespace rubble
