// The polygon engine's compliant rubber ring (dem.ring_stiffness_ratio > 0): each boundary
// particle is tied to an anchor that moves with the ring's velocity field by a spring and a
// critical damper. Against mechanics: it imposes the homogeneous field, it holds a steady
// force at the spring's stiffness (Hooke), a particle joins it without a jolt, a sample it
// loads to 1 MPa has the springs' stress equal to the Love-Weber sum over all contacts (the
// average-stress theorem), and the scene keys resolve and are checked.
#include "interfaces/boundary_stress.h"
#include "rubble/dem/polygon_engine.h"
#include "rubble/error.h"
#include "rubble/io/scene_reader.h"
#include "rubble/stage_runner.h"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

using namespace rubble;
using rubble::dem::PolygonEngine;
using rubble::dem::PolygonEngineDef;

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadius = 0.05; // m, the octagons' circumradius

ConvexPolygon octagon(double x, double y)
{
  std::vector<Vec2> v;
  for (int k = 0; k < 8; ++k)
    v.emplace_back(x + kRadius * std::cos(kPi * k / 4), y + kRadius * std::sin(kPi * k / 4));
  return ConvexPolygon(v);
}

/// Twelve separate octagons on a circle of 1 m: no contacts, and every one is on the ring.
PolygonEngineDef ring_def(double ring_fraction, double gravity = 0.0)
{
  PolygonEngineDef d;
  d.dem.ring_stiffness = ring_fraction * d.dem.normal_stiffness;
  if (gravity != 0.0)
    d.effects.gravity = GravityDef{Vec2(0.0, -gravity)};
  return d;
}

void add_circle(PolygonEngine& e, std::vector<ParticleId>& ids)
{
  for (int k = 0; k < 12; ++k)
    ids.push_back(
        e.add_particle({octagon(std::cos(kPi * k / 6), std::sin(kPi * k / 6)), 0, {0, 0}, 0}));
}

Vec2 centre_of(const PolygonEngine& e, ParticleId id)
{
  return e.shape(id).centroid();
}
} // namespace

TEST(CompliantRing, ImposesTheVelocityGradient)
{
  // As the rigid ring's test (test_polygon_engine.cc): the boundary's width and height
  // stretch by exp(L_xx t) and exp(L_yy t). The particles start at rest while their anchors
  // move; a critically damped follower's lag decays as (t / tau) exp(-t / tau), tau =
  // sqrt(m / k_ring), and 0.04 s is about 13 tau here.
  PolygonEngine e(ring_def(0.1));
  std::vector<ParticleId> ids;
  add_circle(e, ids);
  e.set_boundary(BoundaryType::rubber_ring);
  const BoundaryState b0 = e.boundary_state();
  ASSERT_EQ(b0.n_boundary_particles, 12);
  Mat2 l = Mat2::Zero();
  l(0, 0) = 0.5;
  l(1, 1) = -1.0;
  e.set_boundary_velocity_gradient(l);
  const int n = static_cast<int>(0.04 / e.time_step());
  e.step(n);
  const double t = n * e.time_step();
  const double tau = std::sqrt(e.mass(ids[0]) / (0.1 * PolygonEngineDef{}.dem.normal_stiffness));
  ASSERT_GT(t / tau, 10.0);
  // Reason: the start-up lag left after t is at most |L| x (largest distance 1 m) x tau x
  // (t / tau) exp(-t / tau), relative to the 2 m extent; the field accelerates a particle by
  // L^2 (x - c), which the spring supplies with a steady lag of L^2 tau^2 (relative); plus
  // the forward-step error of the rigid ring's test, n dt^2.
  const double tolerance =
      1.0 * tau * (t / tau) * std::exp(-t / tau) / 2.0 + tau * tau + n * std::pow(e.time_step(), 2);
  const BoundaryState b1 = e.boundary_state();
  EXPECT_EQ(b1.n_boundary_particles, 12);
  EXPECT_NEAR(b1.width / b0.width, std::exp(0.5 * t), tolerance);
  EXPECT_NEAR(b1.height / b0.height, std::exp(-1.0 * t), tolerance);
}

TEST(CompliantRing, HoldsASteadyForceAtItsStiffness)
{
  // Gravity on ring particles that joined at rest (their anchor where they were): each comes
  // to rest m g / k_ring below its anchor, the spring balancing its weight (Hooke), whatever
  // its place on the ring. The rigid ring (k_ring = 0) does not let them move at all.
  constexpr double kGravity = 9.81;
  for (const double fraction : {0.01, 0.1})
  {
    PolygonEngine e(ring_def(fraction, kGravity));
    std::vector<ParticleId> ids;
    add_circle(e, ids);
    std::vector<Vec2> start;
    for (ParticleId id : ids)
      start.push_back(centre_of(e, id));
    e.set_boundary(BoundaryType::rubber_ring);
    const double k = fraction * PolygonEngineDef{}.dem.normal_stiffness;
    const double tau = std::sqrt(e.mass(ids[0]) / k);
    e.step(static_cast<int>(40.0 * tau / e.time_step())); // exp(-40): at rest
    const double sag = e.mass(ids[0]) * kGravity / k;
    // Reason: after 40 tau the transient is below 1e-15 of the sag; the positions are found
    // from coordinates of 1 m (rounding 1e-16 m, 1e-10 of the smallest sag, 1.1e-6 m).
    constexpr double kRestTolerance = 1e-8; // relative
    for (std::size_t k2 = 0; k2 < ids.size(); ++k2)
    {
      const Vec2 d = centre_of(e, ids[k2]) - start[k2];
      EXPECT_NEAR(d.y() / sag, -1.0, kRestTolerance) << "k_ring = " << fraction << " k_n";
      EXPECT_NEAR(d.x() / sag, 0.0, kRestTolerance);
    }
  }
  PolygonEngine rigid(ring_def(0.0, kGravity));
  std::vector<ParticleId> ids;
  add_circle(rigid, ids);
  const Vec2 x0 = centre_of(rigid, ids[3]);
  rigid.set_boundary(BoundaryType::rubber_ring);
  rigid.step(2000);
  EXPECT_EQ((centre_of(rigid, ids[3]) - x0).norm(), 0.0) << "the rigid ring prescribes v = 0";
}

TEST(CompliantRing, AParticleJoinsWithTheSpringThatBalancesItsForces)
{
  // The octagons first fall freely for one step (force m g), then the ring is set: each
  // joins with its anchor m g / k_ring above it, so the spring carries its weight from the
  // start and it stays where it joined. The one step's velocity g dt is damped out within a
  // few tau: the particle moves by about g dt tau / e, a fraction 0.37 dt / tau of the sag
  // (0.02 here); an anchor at the particle would let it sag by the whole m g / k_ring.
  constexpr double kGravity = 9.81;
  constexpr double kFraction = 0.1;
  PolygonEngine e(ring_def(kFraction, kGravity));
  std::vector<ParticleId> ids;
  add_circle(e, ids);
  e.step(1);
  std::vector<Vec2> joined;
  for (ParticleId id : ids)
    joined.push_back(centre_of(e, id));
  e.set_boundary(BoundaryType::rubber_ring);
  const double k = kFraction * PolygonEngineDef{}.dem.normal_stiffness;
  const double tau = std::sqrt(e.mass(ids[0]) / k);
  e.step(static_cast<int>(40.0 * tau / e.time_step()));
  const double sag = e.mass(ids[0]) * kGravity / k;
  constexpr double kSmoothJoin = 0.1; // of the sag: five times the expected 0.02
  for (std::size_t i = 0; i < ids.size(); ++i)
    EXPECT_LT((centre_of(e, ids[i]) - joined[i]).norm(), kSmoothJoin * sag);
}

TEST(CompliantRing, SceneKeyResolvesAndIsChecked)
{
  const std::string ring = "[boundary]\ntype = \"rubber_ring\"\n";
  const std::string shear = "[[stage]]\ntype = \"biaxial_shear\"\nconfining_pressure_mpa = 2\n";
  const SceneDef s = io::read_scene_string("[dem]\nnormal_stiffness_ratio = 1000\n"
                                           "ring_stiffness_ratio = 100\nthickness_m = 0.5\n" +
                                               ring + shear,
                                           "s.toml");
  EXPECT_DOUBLE_EQ(s.dem.ring_stiffness, 100 * 2e6 * 0.5) << "k_ring = kappa_ring p t";
  EXPECT_DOUBLE_EQ(io::read_scene_string(ring + shear, "s.toml").dem.ring_stiffness, 0.0)
      << "the default is the rigid ring";
  const auto message = [](const std::string& text)
  {
    try
    {
      io::read_scene_string(text, "s.toml");
    }
    catch (const Error& e)
    {
      return std::string(e.what()) + " | " + e.where();
    }
    return std::string("no error");
  };
  const std::string box2d =
      message("[dem]\nengine = \"box2d\"\nring_stiffness_ratio = 10\n" + ring + shear);
  EXPECT_NE(box2d.find("polygon engine"), std::string::npos) << box2d;
  EXPECT_NE(box2d.find("s.toml:3:"), std::string::npos) << box2d;
  const std::string walls = message("[dem]\nring_stiffness_ratio = 10\n[boundary]\ntype = "
                                    "\"servo_walls\"\n" +
                                    shear);
  EXPECT_NE(walls.find("not the rubber ring"), std::string::npos) << walls;
  const std::string stiff =
      message("[dem]\nnormal_stiffness_ratio = 100\nring_stiffness_ratio = 1000\n" + ring + shear);
  EXPECT_NE(stiff.find("above the contacts'"), std::string::npos) << stiff;
  const std::string no_p = message("[dem]\nring_stiffness_ratio = 10\n" + ring);
  EXPECT_NE(no_p.find("biaxial_shear"), std::string::npos) << no_p;
  const std::string two =
      message("[dem]\nring_stiffness_ratio = 10\n" + ring + shear +
              "[[stage]]\ntype = \"biaxial_shear\"\nconfining_pressure_mpa = 4\n");
  EXPECT_NE(two.find("one confining pressure"), std::string::npos) << two;
}

TEST(CompliantRing, LoadsASampleWhoseContactsCarryTheSpringsStress)
{
  // 60 grains compacted and loaded hydrostatically to 1 MPa by the stage runner, as in
  // `rubble run`. The engine's stress is the springs' and dampers' forces on the ring
  // particles (the boundary form); in a static assembly the Love-Weber sum over all contacts
  // must equal it (average-stress theorem), so a wrong sign or a missing force fails here.
  constexpr double kPressure = 1.0e6; // Pa
  SceneDef scene = rubble::testing::small_sample_scene(BoundaryType::rubber_ring, kPressure);
  scene.dem.ring_stiffness = 100.0 * kPressure * scene.dem.thickness; // kappa_ring = 100
  scene.effects.local_damping = LocalDampingDef{0.7};
  scene.stages[1].max_cycles = 60000;
  PolygonEngine e(PolygonEngineDef::from_scene(scene));
  rubble::testing::add_small_sample(e);
  e.set_boundary(BoundaryType::rubber_ring);
  StageRunner runner(e, scene);
  std::vector<StageSample> samples;
  ASSERT_TRUE(runner.run(0, samples).reached) << "compaction";
  const StageReport hydro = runner.run(1, samples);
  ASSERT_TRUE(hydro.reached) << "hydrostatic, after " << hydro.cycles << " cycles";
  // Reason: the stage ends when both principal stresses are within its 1 % tolerance.
  constexpr double kStageTolerance = 0.01;
  EXPECT_NEAR(hydro.sigma_1_end, kPressure, kStageTolerance * kPressure);
  EXPECT_NEAR(hydro.sigma_2_end, kPressure, kStageTolerance * kPressure);

  e.step(1); // one step: assembly_stress and contact_loads of the same step
  const Mat2 all =
      rubble::testing::love_weber_all_contacts(e, e.boundary_state().area, scene.dem.thickness);
  const Mat2 boundary = e.assembly_stress().tensor;
  // Reason: as the Box2D ring's test (test_box2d_boundaries.cc): the two differ by the
  // particles' unbalanced forces times their distance to the centre, which the stage's
  // unbalanced-force tolerance bounds to a few % of the stress.
  constexpr double kEquilibrium = 0.05;
  EXPECT_NEAR(all(0, 0), boundary(0, 0), kEquilibrium * kPressure);
  EXPECT_NEAR(all(1, 1), boundary(1, 1), kEquilibrium * kPressure);
  EXPECT_NEAR(all(0, 1), boundary(0, 1), kEquilibrium * kPressure);
  EXPECT_GT(boundary.trace(), 1.5 * kPressure) << "the single step carries the pressure too";
}
