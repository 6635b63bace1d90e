#pragma once
/// @file
/// The K-field plate of the crack-growth tests and benchmark: a square with a straight crack
/// from its left edge to its centre, loaded on its outer boundary by the tractions of the
/// Williams mode-I field, whose exact solution inside is that field.

#include "fem/fem_test_util.h"
#include "rubble/fem/critical_distance.h"
#include "rubble/fem/xfem_solver.h"

#include <array>
#include <cmath>
#include <vector>

namespace rubble::testing
{

/// The K-field plate: a square [-S, S]^2 with a straight crack from the left edge to the
/// centre, loaded on its outer boundary by the tractions of the Williams mode-I field of
/// stress intensity K (the exact solution inside is then that field, whose crack faces are
/// free). The material's K_Ic is chosen so that the averaging radius is S / 2.
struct KFieldPlate
{
  static constexpr double S = 0.1;            ///< m, half side
  static constexpr double t = 1.0;            ///< m
  static constexpr int kSegmentsPerSide = 64; ///< traction pieces per side (uniform each)
  MaterialDef material;
  ConvexPolygon shape{std::vector<Vec2>{{-S, -S}, {S, -S}, {S, S}, {-S, S}}};
  double K_Ic = 0.0;

  KFieldPlate()
  {
    material = sandstone();
    const double sigma_t = material.ucs / material.hoek_brown_mi;
    K_Ic = sigma_t * std::sqrt(0.5 * S) / fem::kRingTipFactor;
    material.fracture_toughness = K_Ic;
  }

  /// Williams mode-I stress (Pa, tension positive) at x for a tip at `tip`.
  static Eigen::Vector3d stress(double K, const Vec2& x, const Vec2& tip)
  {
    const Vec2 d = x - tip;
    const double r = d.norm(), th = std::atan2(d.y(), d.x());
    const double f = K / std::sqrt(2.0 * M_PI * r);
    const double c = std::cos(0.5 * th), s = std::sin(0.5 * th);
    const double s3 = std::sin(1.5 * th), c3 = std::cos(1.5 * th);
    return Eigen::Vector3d(f * c * (1 - s * s3), f * c * (1 + s * s3), f * c * s * c3);
  }

  /// The boundary tractions as loads spread over kSegmentsPerSide pieces of each side.
  std::vector<PointLoad> loads(double K, const Vec2& tip) const
  {
    std::vector<PointLoad> out;
    const double len = 2.0 * S / kSegmentsPerSide;
    const std::array<Vec2, 4> start{{Vec2(-S, -S), Vec2(S, -S), Vec2(S, S), Vec2(-S, S)}};
    const std::array<Vec2, 4> dir{{Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)}};
    for (int side = 0; side < 4; ++side)
    {
      const Vec2 n(dir[side].y(), -dir[side].x()); // outward (counter-clockwise boundary)
      for (int k = 0; k < kSegmentsPerSide; ++k)
      {
        const Vec2 mid = start[side] + (k + 0.5) * len * dir[side];
        const Eigen::Vector3d s = stress(K, mid, tip);
        const Vec2 traction(s[0] * n.x() + s[2] * n.y(), s[2] * n.x() + s[1] * n.y());
        out.push_back({mid, traction * len * t, len});
      }
    }
    return out;
  }

  /// The crack on a mesh of nx x nx cells: from the left edge to the centre, inside a row of
  /// cells (so that it cuts them).
  static std::vector<Vec2> crack(int nx)
  {
    const double y0 = 0.31 * 2.0 * S / nx;
    return {{-S, y0}, {0.0, y0}};
  }

  /// The critical-distance tip stress sigma_yy on an nx x nx mesh under K = K_Ic, over its
  /// exact value kRingTipFactor K_Ic / sqrt(R) (sigma_t): the discretization's accuracy.
  double tip_stress_ratio(int nx) const
  {
    CrackDef def;
    def.target_elements = nx * nx;
    fem::XfemModel model(shape, material, t, def);
    const std::vector<Vec2> c = crack(nx);
    model.set_crack(c);
    model.solve(loads(K_Ic, c.back()));
    const double R = fem::averaging_radius(material);
    return model.nonlocal_stress(c.back(), R, {1.0, 0.0})[1] /
           (fem::kRingTipFactor * K_Ic / std::sqrt(R));
  }

  /// Whether the crack grows at K = factor x K_Ic on a mesh of nx x nx cells.
  bool grows(int nx, double factor) const
  {
    CrackDef def;
    def.target_elements = nx * nx;
    fem::XfemOptions one_step;
    one_step.max_growth_steps = 1; // the first step is what the rule decides
    fem::XfemSolver solver(def, one_step);
    CrackHistory history{crack(nx)};
    CrackAnalysisInput in;
    in.id = {0, 0};
    in.shape = &shape;
    in.material = &material;
    in.thickness = t;
    in.history = &history;
    in.loads = loads(factor * K_Ic, history.path.back());
    const CrackResult r = solver.analyse(in);
    return r.n_growth_steps > 0;
  }
};

} // namespace rubble::testing
