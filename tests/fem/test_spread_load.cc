// Spread loads (PointLoad::length > 0) in XfemModel against statics and closed forms: the
// applied resultant force and moment are exact (also wrapped around a polygon vertex and
// across a crack), a uniform pressure on whole edges gives the exact uniform stress on a
// distorted mesh, and a spread load and a point load give the same far field (Saint-Venant)
// while only the spread one keeps the stress under the load bounded as the mesh is refined.
#include "fem/fem_test_util.h"
#include "rubble/fem/xfem_solver.h"

#include <cmath>
#include <gtest/gtest.h>

namespace rubble::fem
{
namespace
{
/// Relative tolerance of results that the discretisation reproduces exactly (statics of the
/// discrete system, uniform stress fields): only the rounding of a direct solve of a few
/// hundred unknowns remains; 1e-9 leaves orders of margin above it.
constexpr double kExactFe = 1e-9;

MaterialDef rock()
{
  return rubble::testing::sandstone();
}

ConvexPolygon pentagon()
{
  return rubble::testing::irregular_pentagon();
}

/// Pin (both components) at the node nearest `a`, roller (y) at the node nearest `b`: a
/// statically determinate support that takes any load.
void pin_and_roller(XfemModel& model, const Vec2& a, const Vec2& b)
{
  model.use_prescribed({{a, 0, 0.0}, {a, 1, 0.0}, {b, 1, 0.0}});
}

struct Resultant
{
  Vec2 force{0, 0};
  double moment = 0.0; // about the polygon's centroid
};

void expect_reactions_balance(const XfemModel& model, const Resultant& applied)
{
  const double f = applied.force.norm();
  EXPECT_LT((model.reactions().force + applied.force).norm(), kExactFe * f);
  EXPECT_NEAR(model.reactions().moment, -applied.moment, kExactFe * f * 1.0); // 1 m lever
}

TEST(SpreadLoad, ResultantOnOneEdgeIsExact)
{
  const ConvexPolygon shape = pentagon();
  XfemModel model(shape, rock(), 0.1, CrackDef{});
  pin_and_roller(model, {-0.5, -0.4}, {0.45, -0.5});
  // On the edge from (0.6, 0.2) to (0.05, 0.55), off the boundary by a little: the load is
  // centred on the projection.
  const Vec2 a(0.6, 0.2), b(0.05, 0.55);
  const Vec2 on_edge = a + 0.4 * (b - a);
  const Vec2 normal = Vec2((b - a).y(), -(b - a).x()).normalized();
  const PointLoad load{on_edge - 0.01 * normal, {-3e3, -5e3}, 0.2};
  model.solve({load});
  expect_reactions_balance(model, {load.force, cross(on_edge - shape.centroid(), load.force)});
}

TEST(SpreadLoad, ResultantWrappedAroundAVertexIsExact)
{
  // Centred on the vertex (0.6, 0.2): half the length on each of its two edges, so the
  // resultant acts at the two half-pieces' middles, F / 2 each.
  const ConvexPolygon shape = pentagon();
  const Vec2 v(0.6, 0.2), prev(0.45, -0.5), next(0.05, 0.55);
  const double L = 0.3;
  const Vec2 F(-4e3, 1e3);
  const Vec2 m_prev = v + 0.25 * L * (prev - v).normalized();
  const Vec2 m_next = v + 0.25 * L * (next - v).normalized();
  const double M =
      cross(m_prev - shape.centroid(), 0.5 * F) + cross(m_next - shape.centroid(), 0.5 * F);
  for (const bool cracked : {false, true})
  {
    XfemModel model(shape, rock(), 0.1, CrackDef{});
    pin_and_roller(model, {-0.5, -0.4}, {-0.55, 0.25});
    if (cracked) // an edge crack ending at the vertex: the load is split across it
      model.set_crack({{0.1, 0.0}, v});
    model.solve({{v, F, L}});
    expect_reactions_balance(model, {F, M});
  }
}

TEST(SpreadLoad, UniformPressureOnEveryEdgeIsHydrostatic)
{
  // Closed form: p on the whole boundary of any polygon gives sigma = -p I everywhere. The
  // FE space holds it exactly, so the consistent load must reproduce it on a distorted mesh.
  const ConvexPolygon shape = pentagon();
  const double p = 2.0e6, t = 0.1;
  std::vector<PointLoad> loads;
  const auto& v = shape.vertices();
  for (std::size_t k = 0; k < v.size(); ++k)
  {
    const Vec2 a = v[k], b = v[(k + 1) % v.size()];
    const Vec2 outward = Vec2((b - a).y(), -(b - a).x()).normalized(); // ccw polygon
    loads.push_back({0.5 * (a + b), -p * (b - a).norm() * t * outward, (b - a).norm()});
  }
  XfemModel model(shape, rock(), t, CrackDef{});
  model.solve(loads);
  for (const ElementResult& e : model.elements())
    EXPECT_LT((e.stress - Eigen::Vector3d(-p, -p, 0.0)).norm(), kExactFe * p);
  EXPECT_LT(model.reactions().force.norm(), kExactFe * p * t);
}

TEST(SpreadLoad, FullEdgePressureOnARectangleIsUniaxial)
{
  // sigma_yy = -p, sigma_xx = sigma_xy = 0 from a pressure on the top and bottom edges.
  const double W = 0.05, H = 0.1, t = 0.05, p = 30e6;
  const ConvexPolygon shape({{-W / 2, -H / 2}, {W / 2, -H / 2}, {W / 2, H / 2}, {-W / 2, H / 2}});
  XfemModel model(shape, rock(), t, CrackDef{});
  model.solve({{{0.0, H / 2}, {0, -p * W * t}, W}, {{0.0, -H / 2}, {0, p * W * t}, W}});
  for (const ElementResult& e : model.elements())
    EXPECT_LT((e.stress - Eigen::Vector3d(0.0, -p, 0.0)).norm(), kExactFe * p);
}

/// A column W x H compressed at the middles of its ends by F, as a point load or spread over
/// `length`; returns the stress at the centre and the largest |sigma_yy| of an element.
struct ColumnResult
{
  Eigen::Vector3d centre;
  double peak = 0.0; // Pa
};
constexpr double kW = 0.1, kH = 0.4, kT = 0.05, kF = 1.0e4;
ColumnResult column(double length, int target)
{
  const ConvexPolygon shape(
      {{-kW / 2, -kH / 2}, {kW / 2, -kH / 2}, {kW / 2, kH / 2}, {-kW / 2, kH / 2}});
  CrackDef def;
  def.target_elements = target;
  XfemModel model(shape, rock(), kT, def);
  model.solve({{{0, kH / 2}, {0, -kF}, length}, {{0, -kH / 2}, {0, kF}, length}});
  ColumnResult r{model.stress_at({0.0, 0.0}), 0.0};
  for (const ElementResult& e : model.elements())
    r.peak = std::max(r.peak, std::abs(e.stress.y()));
  return r;
}

/// Saint-Venant: two widths from the load the stress is uniform to exp(-2 pi) ~ 0.2 % (the
/// slowest decaying self-equilibrated end mode of a strip); with the coarse mesh's own error
/// 1 % pins "the same far field" without being met by accident.
constexpr double kFarField = 0.01;

TEST(SpreadLoad, SameFarFieldAsAPointLoadAndBoundedStressUnderIt)
{
  const double uniform = -kF / (kW * kT);
  const double spread = 0.5 * kW; // half the end width
  const ColumnResult p1 = column(0.0, 200), p2 = column(0.0, 3200);
  const ColumnResult s1 = column(spread, 200), s2 = column(spread, 3200);
  for (const ColumnResult& r : {p1, p2, s1, s2})
  {
    EXPECT_NEAR(r.centre.y(), uniform, kFarField * std::abs(uniform));
    EXPECT_LT(std::abs(r.centre.x()), kFarField * std::abs(uniform));
  }
  EXPECT_NEAR(s2.centre.y(), p2.centre.y(), kFarField * std::abs(uniform));
  // Under the load: a point load's element stress grows as 1 / h (16 x the cells: h / 4),
  // a spread load's tends to the traction F / (length t) it applies.
  const double traction = kF / (spread * kT);
  EXPECT_GT(p2.peak, 2.0 * p1.peak);
  EXPECT_LT(s2.peak, 1.25 * s1.peak);
  EXPECT_LT(s2.peak, 1.25 * traction);
  std::printf("peak |syy| / (F / (length t)): point %.2f -> %.2f, spread %.3f -> %.3f\n",
              p1.peak / traction, p2.peak / traction, s1.peak / traction, s2.peak / traction);
}

} // namespace
} // namespace rubble::fem
