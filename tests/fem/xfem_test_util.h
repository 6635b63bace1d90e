#pragma once
/// @file
/// Material, shapes, prescribed fields and checks shared by the XFEM tests.

#include "fem/fem_test_util.h"
#include "rubble/fem/xfem_solver.h"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

namespace rubble::testing
{

inline Eigen::Matrix3d plane_stress(const MaterialDef& m)
{
  const double E = m.youngs_modulus, nu = m.poisson_ratio, c = E / (1 - nu * nu);
  Eigen::Matrix3d D;
  D << c, c * nu, 0, c * nu, c, 0, 0, 0, c * 0.5 * (1 - nu);
  return D;
}

/// The linear field u = G x at every boundary node of `model`.
inline std::vector<fem::PrescribedDisplacement>
linear_field_on_boundary(const fem::XfemModel& model, const Eigen::Matrix2d& G)
{
  std::vector<fem::PrescribedDisplacement> p;
  for (const Vec2& x : model.nodes())
    if (model.on_boundary(x))
    {
      const Vec2 u = G * x;
      p.push_back({x, 0, u.x()});
      p.push_back({x, 1, u.y()});
    }
  return p;
}

/// Every element's stress and three probes equal `expected` to `tolerance` x its norm.
inline void expect_uniform_stress(const fem::XfemModel& model, const Eigen::Vector3d& expected,
                                  double tolerance)
{
  const double scale = expected.norm();
  for (const fem::ElementResult& e : model.elements())
    EXPECT_LT((e.stress - expected).norm(), tolerance * scale);
  for (const Vec2& probe : {Vec2(0.01, 0.02), Vec2(-0.2, 0.1), Vec2(0.3, -0.25)})
    EXPECT_LT((model.stress_at(probe) - expected).norm(), tolerance * scale);
}

/// A distorted mesh: an irregular pentagon (its cells are all different).
inline ConvexPolygon pentagon()
{
  return ConvexPolygon({{-0.5, -0.4}, {0.45, -0.5}, {0.6, 0.2}, {0.05, 0.55}, {-0.55, 0.25}});
}

/// A bar 1 m x 0.2 m, thickness 0.1 m, pulled by a prescribed end displacement.
struct Bar
{
  ConvexPolygon shape{std::vector<Vec2>{{0, 0}, {1, 0}, {1, 0.2}, {0, 0.2}}};
  double t = 0.1, delta = 1e-4;

  std::vector<fem::PrescribedDisplacement> ends(const fem::XfemModel& model) const
  {
    std::vector<fem::PrescribedDisplacement> p;
    for (const Vec2& x : model.nodes())
    {
      if (x.x() < 1e-12)
        p.push_back({x, 0, 0.0});
      if (x.x() > 1 - 1e-12)
        p.push_back({x, 0, delta});
    }
    p.push_back({{0, 0}, 1, 0.0});
    p.push_back({{1, 0}, 1, 0.0});
    return p;
  }
  static double right_reaction(const fem::XfemModel& model)
  {
    double f = 0.0;
    for (const auto& [node, r] : model.reactions().nodal)
      if (model.nodes()[node].x() > 1 - 1e-12)
        f += r.x();
    return f;
  }
};

/// A shape with its contact loads.
struct LoadedShape
{
  ConvexPolygon shape;
  std::vector<PointLoad> loads;
};

/// The stability cases: a 0.1 mm hexagon squeezed hard, a 100 x 1 mm rod in three-point
/// bending, a sliver triangle pulled apart.
inline std::vector<LoadedShape> tiny_slender_sliver()
{
  std::vector<LoadedShape> cases;
  cases.push_back({regular(6, 1e-4, 0.0), {{{1e-4, 0}, {-50, 0}}, {{-1e-4, 0}, {50, 0}}}});
  const ConvexPolygon rod({{-0.05, -0.0005}, {0.05, -0.0005}, {0.05, 0.0005}, {-0.05, 0.0005}});
  cases.push_back(
      {rod, {{{0, 0.0005}, {0, -2e3}}, {{-0.05, -0.0005}, {0, 1e3}}, {{0.05, -0.0005}, {0, 1e3}}}});
  const ConvexPolygon sliver = ConvexPolygon({{0, 0}, {0.05, 0}, {0.025, 0.001}}).centred();
  cases.push_back({sliver, {{sliver.vertex(0), {1e4, 0}}, {sliver.vertex(1), {-1e4, 0}}}});
  return cases;
}

/// Finite stresses, and pieces exactly when broken.
inline void expect_sane(const fem::XfemAnalysisDetail& d)
{
  for (const fem::ElementResult& e : d.elements)
    EXPECT_TRUE(std::isfinite(e.stress.norm()));
  if (d.result.outcome == CrackOutcome::broken)
  {
    EXPECT_TRUE(d.result.piece_a && d.result.piece_b);
  }
  else
  {
    EXPECT_FALSE(d.result.piece_a || d.result.piece_b);
  }
}

} // namespace rubble::testing
