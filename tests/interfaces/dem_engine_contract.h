#pragma once
/// @file
/// The DemEngine contract as a reusable check. Every engine (the test double now, the
/// polygon and Box2D engines later) must pass it on an empty engine.

#include "rubble/dem_engine.h"
#include "rubble/geometry/split.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace rubble::testing
{

inline ConvexPolygon square(double x, double y, double side)
{
  return ConvexPolygon({{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}});
}

/// Ids, generations, removal, states in id order, and breakage events that conserve area
/// and pass on the parent's rigid-body velocity field. `velocity_tolerance` (m/s) is that of
/// the engine's storage: the default is for double precision (velocities are sums of a few
/// products of O(1) numbers); an engine that stores them in float passes its own.
inline void check_dem_engine_contract(DemEngine& engine, double velocity_tolerance = 1e-12)
{
  // Reason: children's areas are computed from the split polygons; rounding only.
  constexpr double kAreaTolerance = 1e-12;
  const double kVelocityTolerance = velocity_tolerance;

  ASSERT_EQ(engine.n_particles(), 0u);
  const ParticleId a = engine.add_particle({square(0, 0, 0.05), 0, {1.0, 0.0}, 2.0});
  const ParticleId b = engine.add_particle({square(0.2, 0, 0.05), 0, {0.0, 0.0}, 0.0});
  const ParticleId c = engine.add_particle({square(0.4, 0, 0.05), 0, {0.0, 0.0}, 0.0});
  EXPECT_EQ(engine.n_particles(), 3u);
  EXPECT_TRUE(engine.alive(a) && engine.alive(b) && engine.alive(c));
  EXPECT_NE(a, b);

  // Removal makes the id stale, even if the slot is reused.
  engine.remove_particle(b);
  EXPECT_FALSE(engine.alive(b));
  EXPECT_EQ(engine.n_particles(), 2u);
  const ParticleId d = engine.add_particle({square(0.2, 0.2, 0.05), 0, {0, 0}, 0});
  EXPECT_TRUE(engine.alive(d));
  EXPECT_FALSE(engine.alive(b)) << "a stale id must not alias the particle in its slot";

  // States come in increasing id order.
  std::vector<ParticleState> states;
  engine.particle_states(states);
  ASSERT_EQ(states.size(), 3u);
  for (std::size_t i = 1; i < states.size(); ++i)
    EXPECT_TRUE(states[i - 1].id < states[i].id);

  // Breakage: split a along its vertical midline.
  const ConvexPolygon parent = engine.shape(a);
  std::vector<ParticleState> before;
  engine.particle_states(before);
  ParticleState pa;
  for (const ParticleState& s : before)
    if (s.id == a)
      pa = s;
  const Vec2 mid = parent.centroid();
  SplitResult cut = split(parent, mid, mid + Vec2(0.0, 1.0));
  ASSERT_EQ(cut.status, SplitStatus::split);
  std::vector<ParticleId> children;
  engine.apply_breakage({BreakageEvent{a, *cut.left, *cut.right}}, children);
  ASSERT_EQ(children.size(), 2u);
  EXPECT_FALSE(engine.alive(a));
  EXPECT_EQ(engine.n_particles(), 4u); // c, d and the two children
  double area = 0.0;
  std::vector<ParticleState> after;
  engine.particle_states(after);
  for (const ParticleId child : children)
  {
    ASSERT_TRUE(engine.alive(child));
    const ConvexPolygon s = engine.shape(child);
    area += s.area();
    for (const ParticleState& st : after)
      if (st.id == child)
      {
        const Vec2 r = s.centroid() - parent.centroid();
        const Vec2 expected = pa.velocity + pa.angular_velocity * Vec2(-r.y(), r.x());
        EXPECT_NEAR((st.velocity - expected).norm(), 0.0, kVelocityTolerance);
        EXPECT_NEAR(st.angular_velocity, pa.angular_velocity,
                    kVelocityTolerance * std::max(1.0, std::abs(pa.angular_velocity)));
        EXPECT_EQ(st.material, pa.material);
      }
  }
  EXPECT_NEAR(area, parent.area(), kAreaTolerance * parent.area());

  // No contact load may refer to a removed particle.
  std::vector<ContactLoad> loads;
  engine.contact_loads(loads);
  for (const ContactLoad& l : loads)
  {
    EXPECT_TRUE(engine.alive(l.particle));
    EXPECT_TRUE(l.partner == kWallPartner || engine.alive(l.partner));
  }
}

} // namespace rubble::testing
