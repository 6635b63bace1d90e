// The abstract interfaces, checked on the test doubles; the backend registry; and the rule
// that a simulation builds only what its scene declares.
#include "doubles/fake_dem_engine.h"
#include "doubles/scripted_crack_solver.h"
#include "interfaces/dem_engine_contract.h"
#include "rubble/backend_registry.h"
#include "rubble/error.h"
#include "rubble/simulation.h"

#include <gtest/gtest.h>

using namespace rubble;
using rubble::testing::FakeDemEngine;
using rubble::testing::ScriptedCrackSolver;
using rubble::testing::square;

TEST(DemEngineContract, FakeEngineHonoursIt)
{
  FakeDemEngine engine;
  rubble::testing::check_dem_engine_contract(engine);
}

TEST(DemEngineContract, ScriptedLoadsComeInPairsAndVanishWithTheirParticles)
{
  FakeDemEngine engine;
  const ParticleId a = engine.add_particle({square(0, 0, 1), 0, {0, 0}, 0});
  const ParticleId b = engine.add_particle({square(1, 0, 1), 0, {0, 0}, 0});
  engine.script_contact(a, b, {1.0, 0.5}, {-10.0, 0.0});
  std::vector<ContactLoad> loads;
  engine.contact_loads(loads);
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_EQ((loads[0].force + loads[1].force).norm(), 0.0); // action = reaction
  engine.remove_particle(b);
  loads.clear();
  engine.contact_loads(loads);
  EXPECT_TRUE(loads.empty());
}

TEST(DemEngineContract, FakeEngineMovesRigidly)
{
  // Free motion for t = 0.5 s: the centroid moves by v t, the area is unchanged.
  FakeDemEngine engine(2500.0, 1.0, 1e-3);
  const ParticleId a = engine.add_particle({square(0, 0, 1), 0, {2.0, -1.0}, 0.7});
  engine.step(500);
  const ConvexPolygon s = engine.shape(a);
  EXPECT_NEAR((s.centroid() - Vec2(0.5 + 1.0, 0.5 - 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.area(), 1.0, 1e-12);
}

namespace
{
CrackAnalysisInput input_for(ParticleId id, const ConvexPolygon& shape, const MaterialDef& m,
                             const CrackHistory& h, int n_loads)
{
  CrackAnalysisInput in;
  in.id = id;
  in.shape = &shape;
  in.material = &m;
  in.history = &h;
  for (int i = 0; i < n_loads; ++i)
    in.loads.push_back({Vec2(0.0, i % 2 ? 0.5 : -0.5), Vec2(0.0, i % 2 ? -1e4 : 1e4)});
  return in;
}
} // namespace

TEST(CrackSolverContract, ScriptedSolverBreaksStopsAndIgnoresUnloadedParticles)
{
  ScriptedCrackSolver solver;
  const ConvexPolygon shape = square(-0.5, -0.5, 1.0);
  const MaterialDef m;
  const CrackHistory none;
  const ParticleId p{3, 0}, q{4, 0}, r{5, 0};
  solver.break_along(p, {0.0, -1.0}, {0.0, 1.0});
  solver.crack_to(q, {0.0, -0.5}, {0.0, 0.0});

  const CrackResult broken = solver.analyse(input_for(p, shape, m, none, 2));
  ASSERT_EQ(broken.outcome, CrackOutcome::broken);
  ASSERT_TRUE(broken.piece_a && broken.piece_b);
  EXPECT_NEAR(broken.piece_a->area() + broken.piece_b->area(), shape.area(), 1e-12);

  const CrackResult stopped = solver.analyse(input_for(q, shape, m, none, 2));
  EXPECT_EQ(stopped.outcome, CrackOutcome::stopped);
  EXPECT_FALSE(stopped.piece_a.has_value());
  EXPECT_EQ(stopped.history.path.size(), 2u);

  EXPECT_EQ(solver.analyse(input_for(r, shape, m, none, 4)).outcome, CrackOutcome::no_crack);
  // One load cannot be in equilibrium: nothing to analyse, and no crash.
  EXPECT_EQ(solver.analyse(input_for(p, shape, m, none, 1)).outcome, CrackOutcome::no_crack);
  EXPECT_EQ(solver.analyse(input_for(p, shape, m, none, 0)).outcome, CrackOutcome::no_crack);
}

TEST(BackendRegistry, UnknownNamesListWhatIsAvailable)
{
  BackendRegistry registry;
  SceneDef scene;
  scene.dem.engine = "nonexistent";
  try
  {
    registry.make_dem_engine(scene);
    FAIL() << "no error";
  }
  catch (const Error& e)
  {
    EXPECT_NE(e.problem().find("'nonexistent' is not available"), std::string::npos);
    EXPECT_NE(e.problem().find("none is built"), std::string::npos);
  }
  registry.add_dem_engine("fake",
                          [](const SceneDef&) { return std::make_unique<FakeDemEngine>(); });
  try
  {
    registry.make_dem_engine(scene);
    FAIL() << "no error";
  }
  catch (const Error& e)
  {
    EXPECT_NE(e.problem().find("available: fake"), std::string::npos);
  }
  scene.dem.engine = "fake";
  EXPECT_EQ(registry.make_dem_engine(scene)->name(), "fake");
}

namespace
{
/// A registry whose factories count how often they are called.
struct CountingRegistry
{
  BackendRegistry registry;
  int dem_built = 0, crack_built = 0;
  CountingRegistry()
  {
    registry.add_dem_engine("fake",
                            [this](const SceneDef&)
                            {
                              ++dem_built;
                              return std::make_unique<FakeDemEngine>();
                            });
    registry.add_crack_solver("scripted",
                              [this](const SceneDef&)
                              {
                                ++crack_built;
                                return std::make_unique<ScriptedCrackSolver>();
                              });
  }
};

SceneDef small_scene()
{
  SceneDef s;
  s.particles.count = 20;
  s.dem.engine = "fake";
  s.crack.solver = "scripted";
  return s;
}
} // namespace

TEST(Simulation, BuildsNoBackendTheSceneDoesNotDeclare)
{
  CountingRegistry c;
  Simulation sim(small_scene(), c.registry);
  const RunReport report = sim.run();
  EXPECT_EQ(report.particles.shapes.size(), 20u);
  EXPECT_EQ(c.dem_built, 0);
  EXPECT_EQ(c.crack_built, 0);
  EXPECT_FALSE(report.dem_built || report.crack_solver_built);
}

TEST(Simulation, CheckRefusesABackendThatIsNotAvailable)
{
  CountingRegistry c;
  SceneDef s = small_scene();
  s.effects.breakage = BreakageDef{};
  s.crack.solver = "xfem";
  EXPECT_THROW(Simulation(s, c.registry).check(), Error);
  s.crack.solver = "scripted";
  EXPECT_NO_THROW(Simulation(s, c.registry).check());
  EXPECT_EQ(c.crack_built, 0) << "check() must not build anything";
}

TEST(Simulation, ExplicitParticlesKeepTheirShapeAndMaterial)
{
  CountingRegistry c;
  SceneDef s = small_scene();
  s.materials.push_back(MaterialDef{});
  s.materials.back().name = "granite";
  s.particles.source = ParticleSource::explicit_list;
  s.particles.explicit_particles = {{{{0, 0}, {1, 0}, {0, 1}}, ""},
                                    {{{2, 0}, {3, 0}, {3, 1}, {2, 1}}, "granite"}};
  const RunReport r = Simulation(s, c.registry).run();
  ASSERT_EQ(r.particles.shapes.size(), 2u);
  EXPECT_DOUBLE_EQ(r.solid_area, 1.5);
  EXPECT_EQ(r.particles.material[0], 0);
  EXPECT_EQ(r.particles.material[1], 1);
}
