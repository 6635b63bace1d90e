// The polygon DEM engine against hand calculations and mechanics: the contact law, energy
// conservation, static equilibrium, Coulomb sliding, invariance under rotation, the broad
// phase against brute force, and the interface contract.
#include "interfaces/dem_engine_contract.h"
#include "rubble/dem/polygon_engine.h"
#include "rubble/error.h"
#include "rubble/geometry/overlap.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/geometry/split.h"
#include "rubble/state_io.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <memory>

using namespace rubble;
using rubble::dem::PolygonEngine;
using rubble::dem::PolygonEngineDef;
using rubble::testing::square;

namespace
{
constexpr double kPi = 3.14159265358979323846;

PolygonEngineDef plain(double safety = 0.2)
{
  PolygonEngineDef d;
  d.dem.time_step_safety = safety;
  return d;
}

/// Sum of the contact forces on `id`.
Vec2 contact_force_on(const DemEngine& e, ParticleId id, ParticleId partner = {})
{
  std::vector<ContactLoad> loads;
  e.contact_loads(loads);
  Vec2 f = Vec2::Zero();
  for (const ContactLoad& l : loads)
    if (l.particle == id && (!partner.valid() || l.partner == partner))
      f += l.force;
  return f;
}

/// A floor: a wide fixed rectangle whose top is at y = 0.
ParticleDef floor_def()
{
  return ParticleDef{ConvexPolygon({{-5, -1}, {5, -1}, {5, 0}, {-5, 0}}), 0, {0, 0}, 0, true};
}
} // namespace

TEST(PolygonEngine, HonoursTheDemEngineContract)
{
  PolygonEngine engine(plain());
  rubble::testing::check_dem_engine_contract(engine);
}

TEST(PolygonEngine, TwoParticleContactMatchesTheHandCalculation)
{
  // Two 0.1 m squares, faces parallel, overlapping by 2 mm in x over their whole height:
  // overlap 0.002 x 0.1, chord = the 0.1 m vertical segment, depth = A / L = 2 mm,
  // F = k_n * 2 mm = 4e4 N along +x on the right square, at the overlap centroid (0.099, 0.05).
  PolygonEngine e(plain());
  const ParticleId a = e.add_particle({square(0.0, 0.0, 0.1), 0, {0, 0}, 0});
  const ParticleId b = e.add_particle({square(0.098, 0.0, 0.1), 0, {0, 0}, 0});
  e.step(1);
  std::vector<ContactLoad> loads;
  e.contact_loads(loads);
  ASSERT_EQ(loads.size(), 2u);
  const double expected = 2e7 * 0.002;
  // Reason: the overlap is computed from coordinates of order 0.1 m; rounding only.
  constexpr double kForceTolerance = 1e-6; // relative
  for (const ContactLoad& l : loads)
  {
    const double s = l.particle == b ? 1.0 : -1.0;
    EXPECT_NEAR(l.force.x(), s * expected, kForceTolerance * expected);
    EXPECT_NEAR(l.force.y(), 0.0, kForceTolerance * expected);
    EXPECT_NEAR(l.point.x(), 0.099, 1e-12);
    EXPECT_NEAR(l.point.y(), 0.05, 1e-12);
    EXPECT_NEAR(l.length, 0.1, 1e-12) << "the contact length is the chord, the full face";
  }
  (void)a;
}

TEST(PolygonEngine, UndampedCollisionConservesEnergy)
{
  // Head-on collision of two squares, face to face, no friction, no damping. For flat faces
  // the depth A / L is the interpenetration, so the contact is a linear spring and kinetic
  // energy after separation must equal the energy before.
  PolygonEngine e(plain(0.05));
  const ParticleId a = e.add_particle({square(0.0, 0.0, 0.1), 0, {1.0, 0.0}, 0});
  const ParticleId b = e.add_particle({square(0.12, 0.0, 0.1), 0, {-1.0, 0.0}, 0});
  const double before = e.diagnostics().kinetic_energy;
  // Contact lasts about pi sqrt(m_eff / k) = 0.016 s; run 0.1 s.
  e.step(static_cast<int>(0.1 / e.time_step()));
  ASSERT_EQ(e.diagnostics().n_contacts, 0u) << "the particles must have separated";
  const double after = e.diagnostics().kinetic_energy;
  // Reason: leapfrog is symplectic, but a contact starts and ends within a step, which costs
  // O(omega dt) of the energy; omega dt = 0.07 here, and we allow 1 %.
  constexpr double kEnergyTolerance = 1e-2;
  EXPECT_NEAR(after / before, 1.0, kEnergyTolerance);
  std::vector<ParticleState> s;
  e.particle_states(s);
  EXPECT_LT(s[0].velocity.x(), 0.0) << "a must bounce back";
  EXPECT_GT(s[1].velocity.x(), 0.0) << "b must bounce back";
  EXPECT_NEAR(s[0].velocity.x() + s[1].velocity.x(), 0.0, 1e-12) << "momentum is conserved";
  (void)a;
  (void)b;
}

TEST(PolygonEngine, ParticleRestingOnAnotherCarriesItsWeight)
{
  PolygonEngineDef d = plain();
  d.effects.gravity = GravityDef{};
  d.effects.local_damping = LocalDampingDef{0.7};
  PolygonEngine e(d);
  const ParticleId f = e.add_particle(floor_def());
  const ParticleId lower = e.add_particle({square(-0.05, 0.0, 0.1), 0, {0, 0}, 0});
  const ParticleId upper = e.add_particle({square(-0.04, 0.1, 0.08), 0, {0, 0}, 0});
  e.step(static_cast<int>(1.0 / e.time_step())); // 1 s
  const double g = 9.81;
  const double w_upper = e.mass(upper) * g, w_lower = e.mass(lower) * g;
  // Reason: after 1 s of damped settling the unbalanced force is below 1e-6 of the weight.
  constexpr double kStatic = 1e-4; // relative
  const Vec2 on_upper = contact_force_on(e, upper, lower);
  EXPECT_NEAR(on_upper.y(), w_upper, kStatic * w_upper);
  EXPECT_NEAR(on_upper.x(), 0.0, kStatic * w_upper);
  const Vec2 floor_on_lower = contact_force_on(e, lower, f);
  EXPECT_NEAR(floor_on_lower.y(), w_upper + w_lower, kStatic * (w_upper + w_lower));
  EXPECT_LT(e.diagnostics().unbalanced_force_ratio, 1e-4);
}

namespace
{
/// Displacement of a square block after `time` on a floor inclined at `theta` (gravity is
/// tilted instead of the floor), with friction `mu`. With `damped`, Cundall's local damping
/// removes the dynamic overshoot of the suddenly loaded tangential spring (which would
/// otherwise make a block slip below the static limit, as a real suddenly loaded one does).
double slide(double theta, double mu, double time, bool damped)
{
  PolygonEngineDef d = plain(0.1);
  if (damped)
    d.effects.local_damping = LocalDampingDef{0.7};
  d.effects.gravity = GravityDef{Vec2(9.81 * std::sin(theta), -9.81 * std::cos(theta))};
  d.effects.friction = FrictionDef{mu};
  d.effects.viscous_damping = ViscousDampingDef{0.7}; // settles the normal bounce only
  PolygonEngine e(d);
  e.add_particle(floor_def());
  // Start in normal equilibrium: depth = m g cos(theta) / k_n.
  const double side = 0.1;
  const double m = 2500.0 * side * side;
  const double depth = m * 9.81 * std::cos(theta) / 2e7;
  const ParticleId block = e.add_particle({square(0.0, -depth, side), 0, {0, 0}, 0});
  const double x0 = e.shape(block).centroid().x();
  e.step(static_cast<int>(time / e.time_step()));
  return e.shape(block).centroid().x() - x0;
}
} // namespace

TEST(PolygonEngine, BlockOnAnInclineSlidesIfAndOnlyIfTanThetaExceedsMu)
{
  const double mu = 0.5, t = 0.3;
  // Static criterion, just below and just above the limit. Sticking: only the elastic
  // tangential spring gives, m g sin(theta) / k_t ~ 5e-6 m.
  EXPECT_LT(std::abs(slide(std::atan(mu) - 0.02, mu, t, true)), 1e-4);
  EXPECT_GT(slide(std::atan(mu) + 0.02, mu, t, true), 1e-3);
  // Sliding without damping: x = 0.5 g (sin theta - mu cos theta) t^2.
  const double theta = std::atan(mu) + 0.15;
  const double expected = 0.5 * 9.81 * (std::sin(theta) - mu * std::cos(theta)) * t * t;
  const double moved = slide(theta, mu, t, false);
  // Reason: the tangential spring takes a few steps to reach the Coulomb limit, and the
  // block's corners dig in by the depth: a few % of the distance.
  constexpr double kSlideTolerance = 0.05;
  EXPECT_NEAR(moved, expected, kSlideTolerance * expected);
}

namespace
{
/// A small random assembly falling onto a floor under gravity, the whole scene (particles,
/// velocities, floor, gravity) rotated by `phi` about the origin.
PolygonEngine falling_assembly(double phi)
{
  const RigidTransform rot{phi, {0, 0}};
  PolygonEngineDef d = plain();
  d.effects.friction = FrictionDef{0.5};
  d.effects.viscous_damping = ViscousDampingDef{0.1};
  d.effects.local_damping = LocalDampingDef{0.3};
  d.effects.gravity = GravityDef{rot.rotation() * Vec2(0.0, -9.81)};
  PolygonEngine e(d);
  e.add_particle({floor_def().shape.transformed(rot), 0, {0, 0}, 0, true});
  Random r(5);
  const auto types = make_shape_types(ShapeDef{}, r);
  const auto diameters = sample_diameters({{0.035, 0.0}, {0.057, 1.0}}, 40, r);
  PlacementDef place;
  place.solid_fraction = 0.45;
  place.centre = Vec2(0.0, 0.25);
  const Assembly a = generate_assembly(types, diameters, place, r);
  for (const ConvexPolygon& p : a.particles)
  {
    const Vec2 v(r.uniform(-0.2, 0.2), -2.0 + r.uniform(-0.2, 0.2));
    e.add_particle({p.transformed(rot), 0, rot.rotation() * v, r.uniform(-2, 2)});
  }
  return e;
}
} // namespace

TEST(PolygonEngine, RotatingTheSceneRotatesTheResults)
{
  const double phi = 0.7;
  PolygonEngine e0 = falling_assembly(0.0), e1 = falling_assembly(phi);
  e0.step(1000);
  e1.step(1000);
  ASSERT_GT(e0.diagnostics().n_contacts, 10u) << "the test needs contacts to mean something";
  EXPECT_EQ(e0.diagnostics().n_contacts, e1.diagnostics().n_contacts);
  std::vector<ParticleState> s0, s1;
  e0.particle_states(s0);
  e1.particle_states(s1);
  ASSERT_EQ(s0.size(), s1.size());
  const Mat2 r = RigidTransform{phi, {0, 0}}.rotation();
  // Reason: rounding differs between the two frames (1e-16 relative) and a granular flow
  // amplifies it exponentially (measured: about x1000 every 500 steps once the pile forms),
  // so the comparison is made early in the flow, at 1000 steps with the first contacts;
  // 1e-9 m is 1e-8 of a particle.
  constexpr double kPositionTolerance = 1e-9;
  for (std::size_t i = 0; i < s0.size(); ++i)
  {
    EXPECT_NEAR((r * s0[i].position - s1[i].position).norm(), 0.0, kPositionTolerance);
    EXPECT_NEAR(s0[i].angle - s1[i].angle, 0.0, 1e-7);
  }
  // The stress tensor rotates: sigma' = R sigma R^T, so its principal values are the same.
  const AssemblyStress a0 = e0.assembly_stress(), a1 = e1.assembly_stress();
  EXPECT_GT(a0.sigma_1, 0.0);
  EXPECT_NEAR(a0.sigma_1, a1.sigma_1, 1e-6 * a0.sigma_1);
  EXPECT_NEAR(a0.sigma_2, a1.sigma_2, 1e-6 * a0.sigma_1);
  EXPECT_NEAR((r * a0.tensor * r.transpose() - a1.tensor).norm(), 0.0, 1e-6 * a0.sigma_1);
}

TEST(PolygonEngine, SameInputSameResultsBitForBit)
{
  PolygonEngine e0 = falling_assembly(0.3), e1 = falling_assembly(0.3);
  e0.step(3000);
  e1.step(3000);
  std::vector<ParticleState> s0, s1;
  e0.particle_states(s0);
  e1.particle_states(s1);
  for (std::size_t i = 0; i < s0.size(); ++i)
  {
    EXPECT_EQ(s0[i].position.x(), s1[i].position.x());
    EXPECT_EQ(s0[i].position.y(), s1[i].position.y());
    EXPECT_EQ(s0[i].angle, s1[i].angle);
  }
}

TEST(PolygonEngine, BroadPhaseFindsEveryOverlapThatBruteForceFinds)
{
  PolygonEngine e = falling_assembly(0.0);
  e.step(3000); // a pile: many overlaps
  std::vector<ParticleState> states;
  e.particle_states(states);
  // Stop everything, then step once: the engine's contacts are then those of the positions
  // that brute force sees.
  for (const ParticleState& s : states)
    e.set_velocity(s.id, {0, 0}, 0);
  std::vector<ConvexPolygon> shapes;
  for (const ParticleState& s : states)
    shapes.push_back(e.shape(s.id));
  std::size_t brute = 0;
  Overlap o;
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (std::size_t j = i + 1; j < shapes.size(); ++j)
    {
      intersect(shapes[i], shapes[j], o);
      brute += o.overlapping() ? 1 : 0;
    }
  ASSERT_GT(brute, 15u);
  e.step(1);
  EXPECT_EQ(e.diagnostics().n_contacts, brute);
}

TEST(PolygonEngine, RefusesAnUnstableTimeStep)
{
  try
  {
    PolygonEngine e(plain(1.5));
    FAIL() << "no error";
  }
  catch (const Error& err)
  {
    EXPECT_NE(err.problem().find("beyond the stability limit"), std::string::npos);
    EXPECT_NE(err.hint().find("time_step_safety"), std::string::npos);
  }
  EXPECT_THROW(PolygonEngine(plain(0.0)), Error);
  // The step is the critical step times the safety factor.
  PolygonEngine e(plain(0.2));
  const ParticleId a = e.add_particle({square(0, 0, 0.05), 0, {0, 0}, 0});
  EXPECT_DOUBLE_EQ(e.time_step(), 0.2 * std::sqrt(e.mass(a) / 2e7));
}

TEST(PolygonEngine, FrictionCanOnlyBeChangedWhenDeclared)
{
  PolygonEngine e(plain());
  EXPECT_THROW(e.set_friction_coefficient(0.1), Error);
}

TEST(PolygonEngine, RubberRingMovesWithTheVelocityGradient)
{
  // Twelve separate octagons on a circle of 1 m and one at its centre, with no contacts: the
  // twelve are the ring (each owns a vertex of the convex envelope) and follow the prescribed
  // homogeneous field v = L (x - c) in both directions, so that the boundary's width and
  // height stretch by exp(L_xx t) and exp(L_yy t); the centre grain, free of force, stays.
  PolygonEngine e(plain());
  auto octagon = [](double x, double y)
  {
    std::vector<Vec2> v;
    for (int k = 0; k < 8; ++k)
      v.emplace_back(x + 0.05 * std::cos(kPi * k / 4), y + 0.05 * std::sin(kPi * k / 4));
    return ConvexPolygon(v);
  };
  for (int k = 0; k < 12; ++k)
    e.add_particle({octagon(std::cos(kPi * k / 6), std::sin(kPi * k / 6)), 0, {0, 0}, 0});
  const ParticleId centre = e.add_particle({octagon(0.0, 0.0), 0, {0, 0}, 0});
  e.set_boundary(BoundaryType::rubber_ring);
  const BoundaryState b0 = e.boundary_state();
  ASSERT_EQ(b0.n_boundary_particles, 12);
  Mat2 l = Mat2::Zero();
  l(0, 0) = 0.5;  // 1/s, stretch in x
  l(1, 1) = -1.0; // 1/s, compress in y
  e.set_boundary_velocity_gradient(l);
  const int n = static_cast<int>(0.04 / e.time_step()); // 4 % strain in y
  e.step(n);
  const double t = n * e.time_step();
  const BoundaryState b1 = e.boundary_state();
  EXPECT_EQ(b1.n_boundary_particles, 12);
  // Forward steps x <- x + dt L (x - c) give (1 + L dt)^n instead of exp(L t): a relative
  // error of about n (L dt)^2 / 2 <= n dt^2 here (|L| <= 1/s).
  const double tolerance = n * std::pow(e.time_step(), 2);
  EXPECT_NEAR(b1.width / b0.width, std::exp(0.5 * t), tolerance);
  EXPECT_NEAR(b1.height / b0.height, std::exp(-1.0 * t), tolerance);
  std::vector<ParticleState> s;
  e.particle_states(s);
  for (const ParticleState& x : s)
    if (x.id == centre)
    {
      EXPECT_FALSE(x.on_boundary);
      EXPECT_NEAR(x.position.norm(), 0.0, 1e-12);
    }
}

TEST(PolygonEngine, BreakageConservesMomentumAndKineticEnergy)
{
  // Children inherit the parent's rigid-body velocity field v + w x r. Then their linear
  // momentum sums to the parent's (sum m_c v_c = m v, since sum m_c r_c = 0), and so does
  // their kinetic energy (parallel axes: sum (I_c + m_c r_c^2) = I). No spike can come from
  // the split itself; only from contacts, which the pieces of a parent share exactly.
  // Physical masses: the halves are lighter than the one intact grain, which
  // dem.fragment_mass_floor would scale up (tested below).
  PolygonEngineDef def = plain();
  def.dem.fragment_mass_floor = 0.0;
  PolygonEngine e(def);
  std::vector<Vec2> hexagon;
  for (int k = 0; k < 6; ++k)
    hexagon.emplace_back(0.3 + 0.05 * std::cos(k * kPi / 3), -0.2 + 0.04 * std::sin(k * kPi / 3));
  const ConvexPolygon parent(hexagon);
  const ParticleId p = e.add_particle({parent, 0, {0.7, -0.4}, 3.0});
  const double before = e.diagnostics().kinetic_energy;

  const SplitResult cut =
      split(parent, parent.centroid() + Vec2(0.011, -0.3), parent.centroid() + Vec2(-0.004, 0.3));
  ASSERT_EQ(cut.status, SplitStatus::split);
  std::vector<ParticleId> children;
  e.apply_breakage({{p, *cut.left, *cut.right}}, children);
  ASSERT_EQ(children.size(), 2u);
  EXPECT_FALSE(e.alive(p));

  // Reason: the pieces' areas add up to the parent's to 1e-12 (rubble::split), and the
  // velocities are evaluated once: the sums agree to a few ulps of that.
  constexpr double kConservation = 1e-11;
  EXPECT_NEAR(e.diagnostics().kinetic_energy, before, kConservation * before);
  std::vector<ParticleState> s;
  e.particle_states(s);
  ASSERT_EQ(s.size(), 2u);
  Vec2 momentum = Vec2::Zero();
  for (const ParticleState& c : s)
  {
    momentum += e.shape(c.id).area() * c.velocity; // mass ~ area: one material, one thickness
    EXPECT_DOUBLE_EQ(c.angular_velocity, 3.0);
  }
  EXPECT_NEAR((momentum - parent.area() * Vec2(0.7, -0.4)).norm(), 0.0,
              kConservation * parent.area());
}

TEST(PolygonEngine, FragmentMassFloorKeepsTheTimeStepOfTheIntactAssembly)
{
  // An intact assembly of a 0.1 m hexagon and a lighter square of side 0.04 m (m0, which sets the
  // time step). The hexagon breaks into a sliver much lighter than m0 and a large piece.
  // With the floor f, the sliver moves with mass f m0 and the same radius of gyration, the
  // large piece keeps its physical mass, and the step is safety sqrt(min(f m0, ...) / k_n);
  // at f = 0, the physical sliver sets it. Breaking a fragment again does not move the
  // reference m0: it is the intact grains'.
  std::vector<Vec2> hexagon;
  for (int k = 0; k < 6; ++k)
    hexagon.emplace_back(0.05 * std::cos(k * kPi / 3), 0.05 * std::sin(k * kPi / 3));
  const ConvexPolygon parent(hexagon);
  const SplitResult cut = split(parent, {0.045, -1.0}, {0.045, 1.0});
  ASSERT_EQ(cut.status, SplitStatus::split);
  const bool left_is_sliver = cut.left->area() < cut.right->area();
  const ConvexPolygon& sliver = left_is_sliver ? *cut.left : *cut.right;
  const ConvexPolygon& large = left_is_sliver ? *cut.right : *cut.left;
  const ConvexPolygon small_grain = square(0.3, 0.0, 0.04); // side 0.04 m
  ASSERT_LT(sliver.area(), 0.1 * small_grain.area());

  for (const double f : {1.0, 0.5, 0.0})
  {
    PolygonEngineDef def = plain();
    def.dem.fragment_mass_floor = f;
    const double rho_t = def.materials[0].density * def.dem.thickness; // kg/m^2
    const double k = def.dem.normal_stiffness, safety = def.dem.time_step_safety;
    PolygonEngine e(def);
    const ParticleId p = e.add_particle({parent, 0, {0, 0}, 0});
    const ParticleId q = e.add_particle({small_grain, 0, {0, 0}, 0});
    const double m0 = e.mass(q);
    EXPECT_DOUBLE_EQ(e.time_step(), safety * std::sqrt(m0 / k)) << "f = " << f;

    std::vector<ParticleId> children;
    e.apply_breakage({{p, *cut.left, *cut.right}}, children);
    ASSERT_EQ(children.size(), 2u);
    const ParticleId s = left_is_sliver ? children[0] : children[1];
    const ParticleId l = left_is_sliver ? children[1] : children[0];
    const double m_sliver = std::max(f * m0, rho_t * sliver.area());
    EXPECT_DOUBLE_EQ(e.mass(s), m_sliver) << "f = " << f;
    EXPECT_DOUBLE_EQ(e.moment_of_inertia(s) / e.mass(s), sliver.polar_moment() / sliver.area())
        << "the radius of gyration is kept, f = " << f;
    EXPECT_DOUBLE_EQ(e.mass(l), rho_t * large.area()) << "heavier than m0: physical";
    EXPECT_DOUBLE_EQ(e.time_step(), safety * std::sqrt(std::min(m0, m_sliver) / k)) << "f = " << f;

    // The sliver breaks again: its pieces are measured against the intact m0 too.
    const SplitResult again = split(e.shape(s), e.shape(s).centroid() + Vec2(-1.0, 0.0),
                                    e.shape(s).centroid() + Vec2(1.0, 0.0));
    ASSERT_EQ(again.status, SplitStatus::split);
    std::vector<ParticleId> grandchildren;
    e.apply_breakage({{s, *again.left, *again.right}}, grandchildren);
    ASSERT_EQ(grandchildren.size(), 2u);
    for (std::size_t c = 0; c < 2; ++c)
    {
      const double physical = rho_t * (c == 0 ? again.left : again.right)->area();
      EXPECT_DOUBLE_EQ(e.mass(grandchildren[c]), std::max(f * m0, physical)) << "f = " << f;
    }
  }
}

namespace
{
/// 500 grains of the paper's grading thrown together in a box under gravity, with friction
/// and local damping: after a few hundred steps most of them are in contact.
PolygonEngineDef pile_def()
{
  PolygonEngineDef def = plain();
  def.effects.gravity = GravityDef{};
  def.effects.friction = FrictionDef{0.5};
  def.effects.local_damping = LocalDampingDef{0.7};
  return def;
}

std::unique_ptr<PolygonEngine> falling_pile(int threads)
{
  auto engine = std::make_unique<PolygonEngine>(pile_def());
  engine->set_threads(threads);
  Random random(2026);
  const auto types = make_shape_types(ShapeDef{}, random);
  const auto d = sample_diameters({{0.035, 0.0}, {0.045, 0.4}, {0.057, 1.0}}, 500, random);
  PlacementDef place;
  place.solid_fraction = 0.5;
  const Assembly a = generate_assembly(types, d, place, random);
  const double r = 0.5 * a.region_diameter;
  auto wall = [&](double x0, double y0, double x1, double y1)
  {
    engine->add_particle(
        {ConvexPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}), 0, {0, 0}, 0, true});
  };
  wall(-r - 0.2, -r - 0.2, r + 0.2, -r); // floor
  wall(-r - 0.2, -r, -r, 3 * r);         // left
  wall(r, -r, r + 0.2, 3 * r);           // right
  // Thrown towards the centre at 20 m/s per m of distance: the grains collide within
  // a few hundred steps and pack into a pile under gravity.
  for (const ConvexPolygon& p : a.particles)
    engine->add_particle({p, 0, -20.0 * p.centroid(), 0});
  return engine;
}
} // namespace

TEST(PolygonEngine, OneTwoAndThreeThreadsGiveBitIdenticalTrajectories)
{
  // The threads split the pairs and the particles into ranges; the contacts are joined in
  // pair order and the forces summed per particle in that order, so every floating-point
  // operation is the same whatever the number of threads: the trajectories agree bit for
  // bit. 2,000 steps of a 500-grain pile in 20 chunks, so that many Verlet rebuilds and
  // friction springs carried across steps are exercised.
  std::vector<std::unique_ptr<PolygonEngine>> engines;
  for (int threads : {1, 2, 3})
    engines.push_back(falling_pile(threads));
  ASSERT_EQ(engines[1]->threads(), 2);
  std::size_t most_contacts = 0;
  for (int chunk = 0; chunk < 20; ++chunk)
  {
    std::vector<std::vector<ParticleState>> states(engines.size());
    for (std::size_t e = 0; e < engines.size(); ++e)
    {
      engines[e]->step(100);
      engines[e]->particle_states(states[e]);
    }
    most_contacts = std::max(most_contacts, engines[0]->diagnostics().n_contacts);
    for (std::size_t e = 1; e < engines.size(); ++e)
    {
      ASSERT_EQ(states[0].size(), states[e].size());
      for (std::size_t k = 0; k < states[0].size(); ++k)
      {
        const ParticleState &a = states[0][k], &b = states[e][k];
        ASSERT_EQ(a.position.x(), b.position.x())
            << "particle " << k << ", step " << 100 * (chunk + 1);
        ASSERT_EQ(a.position.y(), b.position.y()) << "particle " << k;
        ASSERT_EQ(a.angle, b.angle) << "particle " << k;
        ASSERT_EQ(a.velocity.x(), b.velocity.x()) << "particle " << k;
        ASSERT_EQ(a.velocity.y(), b.velocity.y()) << "particle " << k;
        ASSERT_EQ(a.angular_velocity, b.angular_velocity) << "particle " << k;
      }
      EXPECT_EQ(engines[0]->diagnostics().n_contacts, engines[e]->diagnostics().n_contacts);
    }
  }
  // The comparison means something only if the grains touch: at least one contact per two
  // grains at some point (a settled pile has about two per grain).
  EXPECT_GT(most_contacts, 250u);
}

TEST(PolygonEngine, ThreadUseAlwaysStepsOnThePool)
{
  // A pile of 500 grains on two threads, the pool forced: every step on it.
  auto e = falling_pile(2);
  e->set_thread_use(PolygonEngine::ThreadUse::always);
  e->step(300);
  EXPECT_EQ(e->cycles_on_pool(), 300);
  EXPECT_THROW(e->set_thread_use(PolygonEngine::ThreadUse::automatic, -1.0), Error);
}

TEST(PolygonEngine, SetThreadsKeepsTheStateAndCanGoBackToOne)
{
  // Switching the number of threads mid-run changes nothing in the trajectory.
  auto a = falling_pile(1), b = falling_pile(2);
  a->step(300);
  b->step(100);
  b->set_threads(1);
  b->step(100);
  b->set_threads(0); // every core
  EXPECT_GE(b->threads(), 1);
  b->step(100);
  std::vector<ParticleState> sa, sb;
  a->particle_states(sa);
  b->particle_states(sb);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k)
  {
    ASSERT_EQ(sa[k].position.x(), sb[k].position.x()) << "particle " << k;
    ASSERT_EQ(sa[k].position.y(), sb[k].position.y()) << "particle " << k;
    ASSERT_EQ(sa[k].angle, sb[k].angle) << "particle " << k;
  }
}

namespace
{
/// Expects the two engines' particles, contacts and stresses to be equal to the bit.
void expect_same_state(const PolygonEngine& a, const PolygonEngine& b)
{
  std::vector<ParticleState> sa, sb;
  a.particle_states(sa);
  b.particle_states(sb);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k)
  {
    ASSERT_EQ(sa[k].id.index, sb[k].id.index);
    ASSERT_EQ(sa[k].id.generation, sb[k].id.generation);
    ASSERT_EQ(sa[k].position.x(), sb[k].position.x()) << "particle " << k;
    ASSERT_EQ(sa[k].position.y(), sb[k].position.y()) << "particle " << k;
    ASSERT_EQ(sa[k].angle, sb[k].angle) << "particle " << k;
    ASSERT_EQ(sa[k].velocity.x(), sb[k].velocity.x()) << "particle " << k;
    ASSERT_EQ(sa[k].angular_velocity, sb[k].angular_velocity) << "particle " << k;
    ASSERT_EQ(sa[k].on_boundary, sb[k].on_boundary) << "particle " << k;
  }
  std::vector<ContactLoad> la, lb;
  a.contact_loads(la);
  b.contact_loads(lb);
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t k = 0; k < la.size(); ++k)
  {
    ASSERT_EQ(la[k].force.x(), lb[k].force.x()) << "contact load " << k;
    ASSERT_EQ(la[k].force.y(), lb[k].force.y()) << "contact load " << k;
  }
  EXPECT_EQ(a.diagnostics().cycles, b.diagnostics().cycles);
  EXPECT_EQ(a.boundary_state().area, b.boundary_state().area);
  EXPECT_EQ(a.assembly_stress().tensor, b.assembly_stress().tensor);
}
} // namespace

TEST(PolygonEngine, TheAutomaticThreadChoiceSwitchesWithoutChangingTheTrajectory)
{
  // ThreadUse::automatic compares a window of steps on the pool against one on a single
  // thread; with a probe period of 0 it does so at every window, so that the 2,000 steps
  // switch between the two many times. Switching must not change a bit (the serial and the
  // pooled loops do the same operations in the same order).
  auto serial = falling_pile(1), switching = falling_pile(2);
  switching->set_thread_use(PolygonEngine::ThreadUse::automatic, 0.0);
  for (int chunk = 0; chunk < 20; ++chunk) // the same chunks: the stress averages over one call
  {
    serial->step(100);
    switching->step(100);
  }
  // Both choices were used: every probe runs a window on the other one.
  EXPECT_GT(switching->cycles_on_pool(), 0);
  EXPECT_LT(switching->cycles_on_pool(), 2000);
  EXPECT_EQ(serial->cycles_on_pool(), 0);
  expect_same_state(*serial, *switching); // particles, contacts, stresses to the bit
}

TEST(PolygonEngine, ARestoredCheckpointContinuesBitForBit)
{
  // A pile in contact with friction springs carried across steps, then held by the rubber
  // ring under a compressive boundary field: its state saved, and the run continued twice,
  // by the engine itself on two threads and by a new engine restored from the state on one.
  for (const bool ring : {false, true})
  {
    SCOPED_TRACE(ring ? "rubber ring" : "pile in a box");
    auto a = falling_pile(2);
    // To the collision of the thrown grains, when most of them touch (more than one contact
    // per two grains): the springs and contacts are then in the state.
    while (a->diagnostics().n_contacts <= 250u && a->diagnostics().cycles < 3000)
      a->step(25);
    if (ring)
    {
      a->set_boundary(BoundaryType::rubber_ring);
      a->set_boundary_velocity_gradient(-0.5 * Mat2::Identity());
      a->step(60); // the ring refreshes every 25 steps: the checkpoint falls between two
    }
    ASSERT_GT(a->diagnostics().n_contacts, 100u);
    StateWriter w;
    a->save_state(w);
    PolygonEngine b(pile_def());
    StateReader r(w.bytes());
    b.restore_state(r);
    EXPECT_TRUE(r.done());
    a->step(300);
    b.step(300);
    expect_same_state(*a, b);
  }
}

TEST(PolygonEngine, ACheckpointIsRefusedTruncatedOrIntoAnEngineInUse)
{
  auto error_message = [](auto&& f)
  {
    try
    {
      f();
    }
    catch (const Error& e)
    {
      return std::string(e.what());
    }
    return std::string("(no rubble::Error)");
  };
  auto a = falling_pile(1);
  a->step(50);
  StateWriter w;
  a->save_state(w);
  std::vector<unsigned char> half(
      w.bytes().begin(), w.bytes().begin() + static_cast<std::ptrdiff_t>(w.bytes().size() / 2));
  PolygonEngine b(pile_def());
  StateReader r(half);
  EXPECT_NE(error_message([&] { b.restore_state(r); }).find("ends before"), std::string::npos);
  StateReader again(w.bytes());
  EXPECT_NE(error_message([&] { a->restore_state(again); }).find("already has particles"),
            std::string::npos);
  std::vector<unsigned char> other = w.bytes();
  other[8] ^= 1; // the tag's first character
  StateReader wrong(other);
  PolygonEngine c(pile_def());
  EXPECT_NE(error_message([&] { c.restore_state(wrong); }).find("was expected"), std::string::npos);
}

TEST(PolygonEngine, FieldFrameDampingLeavesTheBoundarysFieldUndamped)
{
  // A grain moving with the boundary's homogeneous field, pulled by gravity along that
  // motion. Cundall's damping in the absolute frame opposes the field's velocity and takes
  // alpha of the pull: dv = (1 - alpha) g dt. In the field frame the grain is at rest
  // relative to the field, so nothing is damped in that step: dv = g dt.
  const double alpha = 0.7, rate = 2.0, g = 9.81;
  for (const DampingFrame frame : {DampingFrame::absolute, DampingFrame::field})
  {
    PolygonEngineDef d = plain();
    d.effects.local_damping = LocalDampingDef{alpha, frame};
    d.effects.gravity = GravityDef{Vec2(0.0, -g)};
    PolygonEngine e(d);
    // Two grains, far apart on the vertical axis: the walls' box is centred on the origin.
    const Mat2 gradient = (Mat2() << 0.5 * rate, 0.0, 0.0, -rate).finished();
    const Vec2 top(0.0, 0.5), bottom(0.0, -0.5);
    const ParticleId a = e.add_particle(
        {square(top.x() - 0.01, top.y() - 0.01, 0.02), 0, gradient * top, 0.0, false});
    e.add_particle(
        {square(bottom.x() - 0.01, bottom.y() - 0.01, 0.02), 0, gradient * bottom, 0.0, false});
    e.set_boundary(BoundaryType::servo_walls);
    e.set_boundary_velocity_gradient(gradient);
    const double v0 = (gradient * top).y();
    e.step(1);
    std::vector<ParticleState> s;
    e.particle_states(s);
    const auto it =
        std::find_if(s.begin(), s.end(), [&](const ParticleState& x) { return x.id == a; });
    ASSERT_NE(it, s.end());
    ASSERT_EQ(e.diagnostics().n_contacts, 0u) << "the grain must move freely";
    const double dv = it->velocity.y() - v0;
    const double expected = -(frame == DampingFrame::field ? 1.0 : 1.0 - alpha) * g * e.time_step();
    // Tolerance: one step of central differences, exact to rounding of a few operations.
    constexpr double kRoundingTolerance = 1e-12;
    EXPECT_NEAR(dv, expected, kRoundingTolerance * std::abs(expected))
        << (frame == DampingFrame::field ? "field" : "absolute");
    EXPECT_EQ(it->velocity.x(), 0.0);
  }
}
