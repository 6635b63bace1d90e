// The Box2D engine's boundaries, driven by the stage runner as in `rubble run`: a small
// sample compacted inside the rubber ring or the servo walls, then loaded hydrostatically to
// 1 MPa, reaches that pressure, and its stress (the boundary form of Love-Weber, from the
// contact forces on the boundary) equals the Love-Weber sum over all contacts, as the
// average-stress theorem requires of a static assembly. And impacts are perfectly inelastic
// (restitution 0).
#include "interfaces/boundary_stress.h"
#include "rubble/dem/box2d_engine.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/stage_runner.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

using namespace rubble;
using rubble::dem::Box2dEngine;
using rubble::dem::Box2dEngineDef;

namespace
{
constexpr double kPressure = 1.0e6; // Pa

SceneDef small_sample_scene(BoundaryType boundary)
{
  SceneDef scene = rubble::testing::small_sample_scene(boundary, kPressure);
  // Box2D's solver residual keeps the unbalanced-force ratio near 5e-3 (README).
  scene.stages[1].unbalanced_force_ratio = 1e-2;
  return scene;
}

class Box2dBoundary : public ::testing::TestWithParam<BoundaryType>
{
};
} // namespace

TEST_P(Box2dBoundary, ReachesTheConfiningPressureAndMeasuresItFromTheContactForces)
{
  const SceneDef scene = small_sample_scene(GetParam());
  Box2dEngine e(Box2dEngineDef::from_scene(scene));
  rubble::testing::add_small_sample(e);
  e.set_boundary(GetParam());
  const std::string name =
      GetParam() == BoundaryType::rubber_ring ? "boundary rubber_ring" : "boundary servo_walls";
  const auto subs = e.substitutions();
  EXPECT_TRUE(std::any_of(subs.begin(), subs.end(),
                          [&](const std::string& x) { return x.rfind(name, 0) == 0; }))
      << "the spring substitute is named";

  StageRunner runner(e, scene);
  std::vector<StageSample> samples;
  const StageReport compaction = runner.run(0, samples);
  ASSERT_TRUE(compaction.reached) << "compaction: void ratio " << compaction.void_ratio_end
                                  << " after " << compaction.cycles << " cycles";
  const StageReport hydro = runner.run(1, samples);
  EXPECT_TRUE(hydro.reached) << "hydrostatic, after " << hydro.cycles << " cycles";
  // Reason: the stage ends when both principal stresses are within its 1 % tolerance.
  constexpr double kStageTolerance = 0.01;
  EXPECT_NEAR(hydro.sigma_1_end, kPressure, kStageTolerance * kPressure);
  EXPECT_NEAR(hydro.sigma_2_end, kPressure, kStageTolerance * kPressure);

  // The engine's stress is the boundary form; the sum over all contacts differs from it by
  // the interior particles' unbalanced forces times their distance to the centre, which the
  // unbalanced-force ratio bounds. Compare single steps (assembly_stress averages the steps
  // of the last step() call; contact_loads are the last step's).
  e.step(1);
  const BoundaryState b = e.boundary_state();
  const Mat2 boundary = e.assembly_stress().tensor;
  const Mat2 all = rubble::testing::love_weber_all_contacts(e, b.area, scene.dem.thickness);
  // Reason: with an unbalanced-force ratio below 1e-2 the interior's resultants are 1 % of a
  // mean contact force each; summed over the sample as a random walk, and weighted by their
  // distance to the centre against the boundary's, they come to a few % of the stress.
  constexpr double kEquilibrium = 0.05;
  EXPECT_LT(e.diagnostics().unbalanced_force_ratio, 1e-2);
  EXPECT_NEAR(all(0, 0), boundary(0, 0), kEquilibrium * kPressure);
  EXPECT_NEAR(all(1, 1), boundary(1, 1), kEquilibrium * kPressure);
  EXPECT_NEAR(all(0, 1), boundary(0, 1), kEquilibrium * kPressure);
  EXPECT_GT(boundary.trace(), 1.5 * kPressure) << "the single step carries the pressure too";
}

INSTANTIATE_TEST_SUITE_P(RingAndWalls, Box2dBoundary,
                         ::testing::Values(BoundaryType::rubber_ring, BoundaryType::servo_walls),
                         [](const ::testing::TestParamInfo<BoundaryType>& p)
                         { return p.param == BoundaryType::rubber_ring ? "Ring" : "Walls"; });

TEST(Box2dEngine, ImpactsArePerfectlyInelastic)
{
  // A square dropped from 0.1 m onto a fixed floor hits it at sqrt(2 g h); with restitution
  // 0 it does not bounce: its upward velocity after the impact stays near zero.
  Box2dEngineDef d;
  d.effects.gravity = GravityDef{};
  Box2dEngine e(d);
  e.add_particle({ConvexPolygon({{-1, -0.2}, {1, -0.2}, {1, 0}, {-1, 0}}), 0, {0, 0}, 0, true});
  const double h = 0.1, side = 0.05;
  const ParticleId p = e.add_particle(
      {ConvexPolygon(
           {{-0.5 * side, h}, {0.5 * side, h}, {0.5 * side, h + side}, {-0.5 * side, h + side}}),
       0,
       {0, 0},
       0});
  const double impact = std::sqrt(2.0 * 9.81 * h);
  double fastest_down = 0.0, fastest_up_after = 0.0;
  std::vector<ParticleState> states;
  const int steps = static_cast<int>(0.4 / e.time_step()); // the fall takes 0.14 s
  for (int k = 0; k < steps; ++k)
  {
    e.step(1);
    states.clear();
    e.particle_states(states);
    for (const ParticleState& s : states)
      if (s.id == p)
      {
        fastest_down = std::max(fastest_down, -s.velocity.y());
        if (fastest_down > 0.9 * impact && s.velocity.y() > 0.0)
          fastest_up_after = std::max(fastest_up_after, s.velocity.y());
      }
  }
  // Reason: the fall is free up to one step's gravity increment (g dt / impact ~ 1e-4).
  constexpr double kFreeFall = 1e-2;
  EXPECT_NEAR(fastest_down, impact, kFreeFall * impact);
  // Reason: restitution 0 stops the normal velocity in the impact; an elastic bounce would
  // give back `impact`, restitution 0.01 one hundredth of it.
  constexpr double kNoBounce = 1e-3;
  EXPECT_LT(fastest_up_after, kNoBounce * impact);
}
