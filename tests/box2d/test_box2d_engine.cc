// The Box2D engine: the interface contract, the conversion to and from Box2D's units, the
// decomposition of polygons with more than 8 vertices, static equilibrium (contact force =
// weight), agreement with the polygon engine on a settled packing, and that what Box2D
// cannot simulate is named, never silently ignored.
#include "interfaces/dem_engine_contract.h"
#include "rubble/dem/box2d_engine.h"
#include "rubble/dem/polygon_engine.h"
#include "rubble/error.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/pile_measures.h"
#include "rubble/state_io.h"

#include <cmath>
#include <gtest/gtest.h>

using namespace rubble;
using rubble::dem::Box2dEngine;
using rubble::dem::Box2dEngineDef;
using rubble::testing::square;

namespace
{
constexpr double kPi = 3.14159265358979323846;

/// Reason: Box2D stores positions, velocities and masses in float (24-bit mantissa,
/// 6e-8 relative); sums over a few fixtures and one conversion each way stay below 1e-6.
constexpr double kFloatRelative = 1e-6;

Box2dEngineDef plain()
{
  return Box2dEngineDef{};
}

/// A regular polygon with `n` vertices of circumradius `r`, centred at `c`, turned by `phi`.
ConvexPolygon regular(std::size_t n, double r, const Vec2& c, double phi = 0.1)
{
  std::vector<Vec2> v;
  for (std::size_t k = 0; k < n; ++k)
  {
    const double a = phi + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
    v.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
  }
  return ConvexPolygon(std::move(v));
}

/// Sum of the contact forces on `id` from `partner`.
Vec2 contact_force_on(const DemEngine& e, ParticleId id, ParticleId partner)
{
  std::vector<ContactLoad> loads;
  e.contact_loads(loads);
  Vec2 f = Vec2::Zero();
  for (const ContactLoad& l : loads)
    if (l.particle == id && l.partner == partner)
      f += l.force;
  return f;
}

ParticleDef floor_def(double half_width = 1.0)
{
  return ParticleDef{
      ConvexPolygon({{-half_width, -0.2}, {half_width, -0.2}, {half_width, 0}, {-half_width, 0}}),
      0,
      {0, 0},
      0,
      true};
}
} // namespace

TEST(Box2dEngine, HonoursTheDemEngineContract)
{
  Box2dEngine engine(plain());
  // Reason: Box2D stores velocities in float; O(1) m/s velocities carry 1e-7 rounding.
  constexpr double kFloatVelocity = 1e-6;
  rubble::testing::check_dem_engine_contract(engine, kFloatVelocity);
}

TEST(Box2dEngine, RefusesACheckpointWithAnErrorThatNamesTheEngineToUse)
{
  // Box2D's contact manifolds and warm-starting impulses are not ours to write: a checkpoint
  // is refused with rubble::Error, never written incomplete.
  Box2dEngine e(plain());
  StateWriter w;
  try
  {
    e.save_state(w);
    ADD_FAILURE() << "save_state did not throw";
  }
  catch (const Error& err)
  {
    EXPECT_NE(std::string(err.what()).find("dem.engine = \"polygon\""), std::string::npos)
        << err.what();
  }
  StateReader r(w.bytes());
  EXPECT_THROW(e.restore_state(r), Error);
}

TEST(Box2dEngine, ScalingRoundTripGivesBackWhatWasPutIn)
{
  Box2dEngine e(plain());
  // A grain of the paper's size, away from the origin, moving and spinning.
  const ConvexPolygon p = regular(6, 0.025, Vec2(0.7, -0.3));
  const Vec2 v(0.31, -0.12);
  const double w = 1.7;
  const ParticleId id = e.add_particle({p, 0, v, w});
  // The scale puts the grain at about one Box2D unit, where Box2D's tolerances are meant.
  const double size_in_box2d = p.equivalent_diameter() * e.units().length;
  EXPECT_GT(size_in_box2d, 0.1);
  EXPECT_LT(size_in_box2d, 10.0);
  // Every derived factor is consistent with length, mass and time.
  const dem::Box2dUnits& u = e.units();
  EXPECT_DOUBLE_EQ(u.force(), u.mass * u.length / (u.time * u.time));
  EXPECT_DOUBLE_EQ(u.impulse() / u.time, u.force());

  std::vector<ParticleState> s;
  e.particle_states(s);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR((s[0].position - p.centroid()).norm(), 0.0, kFloatRelative * p.centroid().norm());
  EXPECT_NEAR((s[0].velocity - v).norm(), 0.0, kFloatRelative * v.norm());
  EXPECT_NEAR(s[0].angular_velocity, w, kFloatRelative * w);
  EXPECT_EQ(s[0].angle, 0.0);
  const ConvexPolygon back = e.shape(id);
  ASSERT_EQ(back.n_vertices(), p.n_vertices());
  for (std::size_t k = 0; k < p.n_vertices(); ++k)
    EXPECT_NEAR((back.vertex(k) - p.vertex(k)).norm(), 0.0, kFloatRelative);
  // Mass and inertia as Box2D computed them from its scaled density, converted back.
  const double density = MaterialDef{}.density;
  EXPECT_NEAR(e.mass(id), density * p.area(), kFloatRelative * density * p.area() * 10);
  EXPECT_NEAR(e.moment_of_inertia(id), density * p.polar_moment(),
              10 * kFloatRelative * density * p.polar_moment());

  // The same with a thickness and a denser first material: the scale follows them.
  Box2dEngineDef d;
  d.dem.thickness = 0.3;
  d.materials.front().density = 3000.0;
  Box2dEngine e2(d);
  const ParticleId id2 = e2.add_particle({p, 0, v, w});
  EXPECT_NEAR(e2.mass(id2), 3000.0 * 0.3 * p.area(), 10 * kFloatRelative * 900.0 * p.area());
}

TEST(Box2dEngine, PolygonsWithMoreThanEightVerticesBecomeSeveralConvexPieces)
{
  // Reason: the piece areas and moments are sums of O(1e-3) double terms.
  constexpr double kExact = 1e-12;
  Random random(3);
  for (std::size_t n : {3u, 8u, 9u, 14u, 15u, 24u, 40u})
  {
    // Irregular: jittered angles on an ellipse, so that no piece is a symmetric copy.
    std::vector<Vec2> v;
    for (std::size_t k = 0; k < n; ++k)
    {
      const double a = 2.0 * kPi * (k + random.uniform(-0.3, 0.3)) / static_cast<double>(n);
      v.push_back(Vec2(0.2 + 0.04 * std::cos(a), 0.1 + 0.025 * std::sin(a)));
    }
    const ConvexPolygon p(v);
    const auto pieces = dem::box2d_convex_pieces(p);
    EXPECT_EQ(pieces.size(), n <= 8 ? 1u : (n - 2 + 5) / 6) << n << " vertices";
    double area = 0.0, polar = 0.0;
    for (const auto& piece : pieces)
    {
      ASSERT_GE(piece.size(), 3u);
      ASSERT_LE(piece.size(), dem::kBox2dMaxPolygonVertices);
      const ConvexPolygon q(piece); // throws if not strictly convex
      EXPECT_EQ(q.n_vertices(), piece.size()) << "a piece has a degenerate vertex";
      area += q.area();
      polar += q.polar_moment() + q.area() * (q.centroid() - p.centroid()).squaredNorm();
    }
    EXPECT_NEAR(area, p.area(), kExact * p.area());
    EXPECT_NEAR(polar, p.polar_moment(), kExact * p.polar_moment());

    // Box2D's mass and inertia from the fixtures equal those of the whole polygon.
    Box2dEngine e(plain());
    const ParticleId id = e.add_particle({p, 0, {0, 0}, 0});
    EXPECT_EQ(e.n_fixtures(id), pieces.size());
    const double rho = MaterialDef{}.density;
    EXPECT_NEAR(e.mass(id), rho * p.area(), 10 * kFloatRelative * rho * p.area());
    EXPECT_NEAR(e.moment_of_inertia(id), rho * p.polar_moment(),
                10 * kFloatRelative * rho * p.polar_moment());
  }
}

TEST(Box2dEngine, ParticleRestingOnAnotherCarriesItsWeight)
{
  Box2dEngineDef d = plain();
  d.effects.gravity = GravityDef{};
  d.effects.friction = FrictionDef{0.5};
  Box2dEngine e(d);
  const ParticleId f = e.add_particle(floor_def());
  const ParticleId lower = e.add_particle({square(-0.05, 0.0, 0.1), 0, {0, 0}, 0});
  const ParticleId upper = e.add_particle({square(-0.04, 0.1, 0.08), 0, {0, 0}, 0});
  e.step(static_cast<int>(0.5 / e.time_step())); // 0.5 s
  const double g = 9.81;
  const double w_upper = e.mass(upper) * g, w_lower = e.mass(lower) * g;
  // Reason: at rest, Box2D's warm-started impulses balance gravity exactly up to float
  // rounding of the per-step impulse and the solver's residual after 8 iterations; 1 % is
  // the requirement and far above both.
  constexpr double kStatic = 1e-2; // relative
  const Vec2 on_upper = contact_force_on(e, upper, lower);
  EXPECT_NEAR(on_upper.y(), w_upper, kStatic * w_upper);
  EXPECT_NEAR(on_upper.x(), 0.0, kStatic * w_upper);
  const Vec2 floor_on_lower = contact_force_on(e, lower, f);
  EXPECT_NEAR(floor_on_lower.y(), w_upper + w_lower, kStatic * (w_upper + w_lower));
  EXPECT_LT(e.diagnostics().unbalanced_force_ratio, kStatic);
  EXPECT_LT(e.diagnostics().kinetic_energy, 1e-6 * w_upper * 0.1) << "at rest";

  // The polygons rest Box2D's skin apart: two skins less at most the allowed skin overlap.
  const double gap =
      e.shape(upper).bounding_box().lower.y() - e.shape(lower).bounding_box().upper.y();
  const double L = e.units().length;
  // Reason: float positions of order 0.1 m x L, rounded; far below the slop.
  constexpr double kRounding = 1e-6;
  EXPECT_GE(gap, (2.0 * dem::kBox2dPolygonSkin - dem::kBox2dLinearSlop) / L - kRounding);
  EXPECT_LE(gap, 2.0 * dem::kBox2dPolygonSkin / L + kRounding);
}

namespace
{
/// The same column of grains dropped between two walls onto a floor, settled on `engine`.
/// Returns its packing measures.
ColumnMeasures settle_column(const std::string& engine, int n, std::uint64_t seed)
{
  SceneDef scene;
  scene.effects.gravity = GravityDef{};
  scene.effects.friction = FrictionDef{0.5};
  scene.effects.viscous_damping = ViscousDampingDef{0.9};
  std::unique_ptr<DemEngine> e;
  if (engine == "box2d")
    e = std::make_unique<Box2dEngine>(Box2dEngineDef::from_scene(scene));
  else
    e = std::make_unique<dem::PolygonEngine>(dem::PolygonEngineDef::from_scene(scene));
  const double width = 0.3;
  Random random(seed);
  const auto types = make_shape_types(ShapeDef{}, random);
  const auto diameters = sample_diameters({{0.035, 0.0}, {0.057, 1.0}}, n, random);
  PlacementDef place;
  place.solid_fraction = 0.4;
  Assembly a = generate_assembly(types, diameters, place, random);
  e->add_particle(floor_def(1.0));
  e->add_particle({ConvexPolygon({{-0.5 * width - 0.1, 0},
                                  {-0.5 * width, 0},
                                  {-0.5 * width, 3.0},
                                  {-0.5 * width - 0.1, 3.0}}),
                   0,
                   {0, 0},
                   0,
                   true});
  e->add_particle({ConvexPolygon({{0.5 * width, 0},
                                  {0.5 * width + 0.1, 0},
                                  {0.5 * width + 0.1, 3.0},
                                  {0.5 * width, 3.0}}),
                   0,
                   {0, 0},
                   0,
                   true});
  for (const ConvexPolygon& p : arrange_in_column(a.particles, width, 0.0))
    e->add_particle({p, 0, {0, 0}, 0});
  // Settle: 1.5 s of simulated time at least, until the unbalanced force is small.
  const int chunk = static_cast<int>(0.05 / e->time_step());
  for (int k = 0; k < 200; ++k)
  {
    e->step(chunk);
    if (k >= 30 && e->diagnostics().unbalanced_force_ratio < 1e-2 &&
        e->diagnostics().kinetic_energy < 1e-4)
      break;
  }
  std::vector<ParticleState> states;
  e->particle_states(states);
  std::vector<ConvexPolygon> shapes;
  for (const ParticleState& s : states)
    if (!s.fixed)
      shapes.push_back(e->shape(s.id));
  return measure_column(shapes, 0.0, width);
}
} // namespace

TEST(Box2dEngine, SettledColumnHasThePolygonEnginesPackingFraction)
{
  // 60 grains dropped into a 0.3 m wide column, three random sets of grains, on both
  // engines. The damping is a viscous contact dashpot at 0.9 of critical, nearly inelastic
  // impacts, which is what Box2D's substitute (restitution 0) is; the contact laws differ
  // (overlap-area springs against rigid contacts), so the grains do not end in the same
  // places and only the statistics of the packing can agree.
  // Reason for the tolerance: measured over 6 seeds, the packing fraction of one such
  // column has a standard deviation of 0.02 on either engine, so the difference of two means
  // of 3 columns has one of 0.016; 0.05 is three of those. A contact law that let grains
  // interpenetrate or stand apart by 5 % of their size would move it by about 10 % (in 2D
  // the solid fraction goes with the square of the grain spacing), 0.07: more than that.
  constexpr double kPackingTolerance = 0.05;
  constexpr int kSeeds = 3;
  double polygon = 0.0, box2d = 0.0;
  for (int k = 0; k < kSeeds; ++k)
  {
    const ColumnMeasures p = settle_column("polygon", 60, 11 + k);
    const ColumnMeasures b = settle_column("box2d", 60, 11 + k);
    EXPECT_NEAR(p.solid_area, b.solid_area, 1e-6 * p.solid_area) << "the same grains";
    EXPECT_GT(p.packing_fraction, 0.55) << "a settled column";
    EXPECT_LT(p.packing_fraction, 0.9);
    polygon += p.packing_fraction / kSeeds;
    box2d += b.packing_fraction / kSeeds;
  }
  EXPECT_NEAR(box2d, polygon, kPackingTolerance) << "polygon " << polygon << ", box2d " << box2d;
}

TEST(Box2dEngine, NamesWhatItCannotSimulate)
{
  Box2dEngineDef d = plain();
  EXPECT_EQ(Box2dEngine(d).substitutions().size(), 1u) << "the contact law, always";
  d.effects.local_damping = LocalDampingDef{0.7};
  d.effects.viscous_damping = ViscousDampingDef{0.1};
  d.effects.friction = FrictionDef{0.5};
  const auto s = Box2dEngine(d).substitutions();
  auto named = [&](const std::string& key)
  {
    return std::any_of(s.begin(), s.end(),
                       [&](const std::string& x) { return x.rfind(key, 0) == 0; });
  };
  EXPECT_TRUE(named("effects.local_damping"));
  EXPECT_TRUE(named("effects.viscous_damping"));
  EXPECT_TRUE(named("effects.friction"));
  EXPECT_TRUE(named("contact law"));
}

TEST(Box2dEngine, TakesThePolygonEnginesTimeStep)
{
  Box2dEngine e(plain());
  const dem::PolygonEngineDef polygon_def;
  dem::PolygonEngine p(polygon_def);
  const ConvexPolygon s = square(0, 0, 0.05);
  e.add_particle({s, 0, {0, 0}, 0});
  p.add_particle({s, 0, {0, 0}, 0});
  EXPECT_DOUBLE_EQ(e.time_step(), p.time_step());
}

TEST(Box2dEngine, RefusesShapesBox2dWouldSilentlyChange)
{
  Box2dEngine e(plain());
  // A triangle with a 0.01 mm edge: Box2D would weld two of its vertices.
  const ConvexPolygon sliver({{0, 0}, {0.05, 0}, {0.05, 1e-5}});
  try
  {
    e.add_particle({sliver, 0, {0, 0}, 0});
    FAIL() << "no error";
  }
  catch (const Error& err)
  {
    EXPECT_NE(err.problem().find("welding"), std::string::npos);
    EXPECT_NE(err.hint().find("polygon"), std::string::npos);
  }
  EXPECT_EQ(e.n_particles(), 0u) << "a refused particle leaves nothing behind";
}

TEST(Box2dEngine, FrictionCanOnlyBeChangedWhenDeclared)
{
  Box2dEngine e(plain());
  EXPECT_THROW(e.set_friction_coefficient(0.1), Error);
}

TEST(Box2dEngine, MergesVerticesBox2dWouldWeldAndNamesIt)
{
  // A breakage fragment: a 50 mm square with one corner cut by a 0.02 mm edge, shorter than
  // Box2D's welding distance (0.05 mm at 50 units/m). Its fixture merges the two close
  // vertices; its mass, inertia and reported shape stay the exact shape's.
  Box2dEngine e(plain());
  const double a = 0.05, cut = 0.02e-3 / std::sqrt(2.0);
  const ConvexPolygon fragment({{0, 0}, {a, 0}, {a, a - cut}, {a - cut, a}, {0, a}});
  EXPECT_EQ(Box2dEngine(plain()).substitutions().size(), 1u);
  const ParticleId id = e.add_particle({fragment, 0, {0, 0}, 0});
  const double rho = MaterialDef{}.density * plain().dem.thickness;
  EXPECT_NEAR(e.mass(id), rho * fragment.area(), kFloatRelative * rho * fragment.area());
  EXPECT_NEAR(e.moment_of_inertia(id), rho * fragment.polar_moment(),
              10 * kFloatRelative * rho * fragment.polar_moment());
  EXPECT_EQ(e.shape(id).n_vertices(), 5u) << "the reported shape is the exact one";
  const auto s = e.substitutions();
  EXPECT_TRUE(std::any_of(s.begin(), s.end(),
                          [](const std::string& x)
                          { return x.rfind("shapes: 1 particle", 0) == 0; }))
      << "the merge is named";
}
