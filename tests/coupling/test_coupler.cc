// The DEM-XFEM coupler on the test doubles: breakage events applied exactly (ids, area and
// mass, no dangling contact), crack histories kept and handed back, slivers refused, body
// frames, boundary particles never analysed, and results independent of the thread count.
#include "doubles/fake_dem_engine.h"
#include "doubles/scripted_crack_solver.h"
#include "interfaces/dem_engine_contract.h"
#include "rubble/coupler.h"
#include "rubble/error.h"
#include "rubble/state_io.h"

#include <cmath>
#include <gtest/gtest.h>

using namespace rubble;
using rubble::testing::FakeDemEngine;
using rubble::testing::ScriptedCrackSolver;
using rubble::testing::square;

namespace
{
/// Reason: areas of pieces come from rubble::split and a rigid transform, exact to rounding.
constexpr double kAreaTolerance = 1e-12;

SceneDef breakage_scene(double min_fragment_fraction = 0.01)
{
  SceneDef s;
  s.effects.breakage = BreakageDef{};
  s.effects.breakage->min_fragment_fraction = min_fragment_fraction;
  return s;
}

/// A row of n unit-ish squares side by side, each loaded by its neighbours (two loads for
/// the inner ones).
std::vector<ParticleId> row(FakeDemEngine& dem, int n)
{
  std::vector<ParticleId> ids;
  for (int i = 0; i < n; ++i)
    ids.push_back(dem.add_particle({square(0.1 * i, 0.0, 0.1), 0, {0, 0}, 0}));
  for (int i = 0; i + 1 < n; ++i)
    dem.script_contact(ids[i], ids[i + 1], {0.1 * (i + 1), 0.05}, {-1000.0, 0.0});
  return ids;
}

double total_area(const DemEngine& dem)
{
  std::vector<ParticleState> states;
  dem.particle_states(states);
  double a = 0.0;
  for (const ParticleState& s : states)
    a += dem.shape(s.id).area();
  return a;
}
} // namespace

TEST(Coupler, AppliesABreakageEventExactly)
{
  FakeDemEngine dem;
  const std::vector<ParticleId> ids = row(dem, 3);
  ScriptedCrackSolver solver;
  // Body frame: centroid at the origin. A vertical cut through the middle square's centre.
  solver.break_along(ids[1], {0.0, -1.0}, {0.0, 1.0});
  const SceneDef scene = breakage_scene();
  Coupler coupler(dem, solver, scene, 1);
  const double area0 = total_area(dem);
  const double mass0 = dem.mass(ids[1]);

  const BreakageRound r = coupler.round();
  EXPECT_EQ(r.analysed, 1); // the end squares have one load each
  EXPECT_EQ(r.skipped_unloaded, 2);
  EXPECT_EQ(r.broken, 1);
  EXPECT_FALSE(dem.alive(ids[1]));
  EXPECT_EQ(dem.n_particles(), 4u);
  EXPECT_NEAR(total_area(dem), area0, kAreaTolerance * area0);

  // The two children: halves of the parent, together its mass, side by side along x.
  std::vector<ParticleState> states;
  dem.particle_states(states);
  double child_mass = 0.0;
  for (const ParticleState& s : states)
    if (s.id != ids[0] && s.id != ids[2])
    {
      child_mass += dem.mass(s.id);
      EXPECT_NEAR(dem.shape(s.id).area(), 0.005, kAreaTolerance);
      EXPECT_NEAR(s.position.y(), 0.05, 1e-12);
    }
  EXPECT_NEAR(child_mass, mass0, kAreaTolerance * mass0);
  // No contact refers to the parent; its cache was freed; it has no history left.
  std::vector<ContactLoad> loads;
  dem.contact_loads(loads);
  for (const ContactLoad& l : loads)
  {
    EXPECT_NE(l.particle, ids[1]);
    EXPECT_NE(l.partner, ids[1]);
  }
  EXPECT_EQ(solver.forgotten(), 1);
  EXPECT_TRUE(coupler.history(ids[1]).empty());
  EXPECT_EQ(coupler.totals().broken, 1);
}

TEST(Coupler, AStoppedCrackIsKeptAndHandedBack)
{
  FakeDemEngine dem;
  const std::vector<ParticleId> ids = row(dem, 3);
  ScriptedCrackSolver solver;
  solver.crack_to(ids[1], {-0.05, 0.0}, {0.01, 0.0});
  const SceneDef scene = breakage_scene();
  Coupler coupler(dem, solver, scene, 1);
  const BreakageRound r = coupler.round();
  EXPECT_EQ(r.newly_cracked, 1);
  EXPECT_EQ(r.broken, 0);
  ASSERT_EQ(coupler.history(ids[1]).path.size(), 2u);
  EXPECT_EQ(coupler.history(ids[1]).path[1], Vec2(0.01, 0.0));
  EXPECT_EQ(coupler.n_cracked(), 1);
  // A second round keeps it (the particle is still cracked, not broken).
  coupler.round();
  EXPECT_EQ(coupler.n_cracked(), 1);
  EXPECT_TRUE(dem.alive(ids[1]));
}

TEST(Coupler, ASliverSplitIsNotMadeAndIsReported)
{
  FakeDemEngine dem;
  const std::vector<ParticleId> ids = row(dem, 3);
  ScriptedCrackSolver solver;
  // A cut 5 % from the right edge: a sliver below the 10 % threshold.
  solver.break_along(ids[1], {0.045, -1.0}, {0.045, 1.0});
  const SceneDef scene = breakage_scene(0.10);
  Coupler coupler(dem, solver, scene, 1);
  const BreakageRound r = coupler.round();
  EXPECT_EQ(r.broken, 0);
  EXPECT_EQ(r.rejected_slivers, 1);
  EXPECT_TRUE(dem.alive(ids[1]));
  // It stays as it was: a crack through it would leave pieces that nothing holds together.
  EXPECT_TRUE(coupler.history(ids[1]).empty());
}

TEST(Coupler, AContactIsSpreadOverAtMostHalfTheParticlesPerimeter)
{
  // 1e8 N between 0.1 m squares (perimeter 0.4 m): the crushing width |F| / (t sigma_ci) is
  // 0.67 m, longer than the particle's boundary. The crack solver gets half the perimeter:
  // the whole particle crushed, not a load that wraps around it (which XFEM refuses).
  FakeDemEngine dem;
  std::vector<ParticleId> ids;
  for (int i = 0; i < 3; ++i)
    ids.push_back(dem.add_particle({square(0.1 * i, 0.0, 0.1), 0, {0, 0}, 0}));
  for (int i = 0; i < 2; ++i)
    dem.script_contact(ids[i], ids[i + 1], {0.1 * (i + 1), 0.05}, {-1e8, 0.0});
  ScriptedCrackSolver solver;
  SceneDef scene = breakage_scene();
  scene.effects.breakage->contact_width = ContactWidth::crushing;
  ASSERT_GT(1e8 / (scene.dem.thickness * scene.materials[0].ucs), 0.4);
  Coupler coupler(dem, solver, scene, 1);
  coupler.round();
  ASSERT_GT(solver.calls(), 0);
  // Reason: the perimeter is a sum of four edge lengths, exact to rounding.
  constexpr double kRounding = 1e-12;
  EXPECT_NEAR(solver.longest_load_over_perimeter(), 0.5, kRounding);
}

TEST(Coupler, SecondFailureSplitsCountGrainsNotAnalyses)
{
  // A sliver from a second failure is refused in every round: it breaks no grain, so it
  // counts none, however often it is analysed. A split that passes the rules counts once.
  FakeDemEngine dem;
  const std::vector<ParticleId> ids = row(dem, 4);
  ScriptedCrackSolver solver;
  solver.break_along(ids[1], {0.045, -1.0}, {0.045, 1.0}, true);
  const SceneDef scene = breakage_scene(0.10);
  Coupler coupler(dem, solver, scene, 1);
  for (int round = 0; round < 3; ++round)
    EXPECT_EQ(coupler.round().second_failure_splits, 0);
  EXPECT_EQ(coupler.totals().rejected_slivers, 3);
  EXPECT_EQ(coupler.totals().second_failure_splits, 0);
  solver.break_along(ids[2], {0.0, -1.0}, {0.0, 1.0}, true);
  const BreakageRound r = coupler.round();
  EXPECT_EQ(r.broken, 1);
  EXPECT_EQ(r.second_failure_splits, 1);
  EXPECT_EQ(coupler.totals().second_failure_splits, 1);
}

TEST(Coupler, AFailedAnalysisLeavesItsParticleAndTheRoundGoesOn)
{
  // Four squares in a row: the two inner ones have two loads. One of them breaks, the other's
  // analysis throws. The round completes, the failing particle is unchanged and counted, on
  // one thread and on two alike.
  for (const int threads : {1, 2})
  {
    FakeDemEngine dem;
    const std::vector<ParticleId> ids = row(dem, 4);
    ScriptedCrackSolver failing;
    failing.fail_on(ids[1]);
    failing.break_along(ids[2], {0.0, -1.0}, {0.0, 1.0});
    const SceneDef scene = breakage_scene();
    Coupler coupler(dem, failing, scene, threads);
    const BreakageRound r = coupler.round();
    EXPECT_EQ(r.analysed, 2);
    EXPECT_EQ(r.failed_analyses, 1);
    EXPECT_EQ(r.broken, 1);
    EXPECT_FALSE(dem.alive(ids[2]));
    EXPECT_TRUE(dem.alive(ids[1]));
    EXPECT_EQ(coupler.totals().failed_analyses, 1);
    EXPECT_NE(coupler.totals().first_failure.find("scripted numerical failure"), std::string::npos);
  }
}

TEST(Coupler, CracksLiveInTheBodyFrame)
{
  // The same particle, turned by 90 degrees before the round: a cut along the body's y axis
  // becomes a cut along the world's x axis, so the two children lie one above the other.
  FakeDemEngine dem(2500.0, 1.0, 1e-3);
  const std::vector<ParticleId> ids = row(dem, 3);
  dem.set_velocity(ids[1], {0.0, 0.0}, 0.5 * M_PI); // rad/s
  dem.step(1000);                                   // 1 s: a quarter turn
  ScriptedCrackSolver solver;
  solver.break_along(ids[1], {0.0, -1.0}, {0.0, 1.0});
  const SceneDef scene = breakage_scene();
  Coupler coupler(dem, solver, scene, 1);
  ASSERT_EQ(coupler.round().broken, 1);
  std::vector<ParticleState> states;
  dem.particle_states(states);
  std::vector<Vec2> centres;
  for (const ParticleState& s : states)
    if (s.id != ids[0] && s.id != ids[2])
      centres.push_back(s.position);
  ASSERT_EQ(centres.size(), 2u);
  EXPECT_NEAR(centres[0].x(), centres[1].x(), 1e-9);
  EXPECT_NEAR(std::abs(centres[0].y() - centres[1].y()), 0.05, 1e-9);
}

TEST(Coupler, TheThreadCountDoesNotChangeTheResult)
{
  auto run = [](int threads)
  {
    FakeDemEngine dem;
    const std::vector<ParticleId> ids = row(dem, 40);
    ScriptedCrackSolver solver;
    for (std::size_t i = 1; i + 1 < ids.size(); i += 3)
      solver.break_along(ids[i], {0.01 * (i % 4) - 0.015, -1.0}, {0.0, 1.0});
    for (std::size_t i = 2; i + 1 < ids.size(); i += 5)
      solver.crack_to(ids[i], {-0.05, 0.0}, {0.0, 0.01});
    const SceneDef scene = breakage_scene();
    Coupler coupler(dem, solver, scene, threads);
    coupler.round();
    std::vector<ParticleState> states;
    dem.particle_states(states);
    std::vector<std::vector<Vec2>> shapes;
    for (const ParticleState& s : states)
      shapes.push_back(dem.shape(s.id).vertices());
    return std::make_pair(coupler.n_cracked(), shapes);
  };
  const auto one = run(1);
  const auto two = run(2);
  const auto four = run(4);
  EXPECT_GT(one.second.size(), 40u);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, four);
}

TEST(Coupler, ACheckpointCarriesTheCracksAndTotals)
{
  // Stopped cracks (histories), broken grains (body shapes of the pieces) and the totals:
  // a new coupler restored from the state holds the same, and refuses a second restore.
  FakeDemEngine dem;
  const std::vector<ParticleId> ids = row(dem, 12);
  ScriptedCrackSolver solver;
  for (std::size_t i = 1; i + 1 < ids.size(); i += 3)
    solver.break_along(ids[i], {0.01, -1.0}, {0.0, 1.0});
  for (std::size_t i = 2; i + 1 < ids.size(); i += 3)
    solver.crack_to(ids[i], {-0.05, 0.0}, {0.0, 0.01});
  const SceneDef scene = breakage_scene();
  Coupler a(dem, solver, scene, 1);
  a.round();
  ASSERT_GT(a.n_cracked(), 0);
  ASSERT_GT(a.totals().broken, 0);
  StateWriter w;
  a.save_state(w);

  Coupler b(dem, solver, scene, 1);
  StateReader r(w.bytes());
  b.restore_state(r);
  EXPECT_TRUE(r.done());
  EXPECT_EQ(b.n_cracked(), a.n_cracked());
  EXPECT_EQ(b.totals().rounds, a.totals().rounds);
  EXPECT_EQ(b.totals().broken, a.totals().broken);
  EXPECT_EQ(b.totals().growth_steps, a.totals().growth_steps);
  std::vector<ParticleState> states;
  dem.particle_states(states);
  for (const ParticleState& s : states)
    EXPECT_EQ(b.history(s.id).path, a.history(s.id).path) << "particle " << s.id.index;

  StateReader again(w.bytes());
  EXPECT_THROW(b.restore_state(again), Error);
}

TEST(Coupler, TheIntervalIsAPercentageOfTheStageCycles)
{
  EXPECT_EQ(Coupler::interval_cycles(0.4, 100000), 400);
  EXPECT_EQ(Coupler::interval_cycles(0.4, 10), 1); // at least one cycle
  EXPECT_THROW(Coupler::interval_cycles(0.0, 100), Error);
}

TEST(Coupler, NeedsTheBreakageEffect)
{
  FakeDemEngine dem;
  ScriptedCrackSolver solver;
  const SceneDef scene; // no [effects.breakage]
  EXPECT_THROW(Coupler(dem, solver, scene), Error);
}
