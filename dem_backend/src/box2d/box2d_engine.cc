#include "rubble/dem/box2d_engine.h"

#include "rubble/error.h"
#include "rubble/geometry/convex_hull.h"
#include "rubble/geometry/overlap.h"

#include <algorithm>
#include <box2d/box2d.h>
#include <cmath>

namespace rubble::dem
{
namespace
{
constexpr const char* kWhere = "dem (box2d engine)";

/// Steps between two searches of the rubber ring's boundary particles: the stage runner's
/// check interval, as in the polygon engine. Reason: in 25 steps a particle moves far less
/// than its size; and with 10 the 25-step stress averages held 2 or 3 refreshes in turn,
/// which showed on the BD 1 MPa sample as samples alternating between 0.88 and 1.12 MPa
/// (their mean was the servo's 1.00 MPa, but no sample came within the hydrostatic stage's
/// 1 % tolerance).
constexpr int kRingRefreshSteps = 25;

/// Shortest edge of a fixture, Box2D units. Reason: b2PolygonShape::Set welds vertices
/// closer than 0.5 b2_linearSlop, which would silently change the shape; we refuse instead.
constexpr double kMinFixtureEdge = 0.5 * b2_linearSlop;

/// The outline Box2D is given for `v` (counter-clockwise, Box2D units): `v` with vertices
/// closer than kMinFixtureEdge to their successor removed, the one of the pair whose
/// removal loses less area. Convex stays convex (dropping a vertex cuts off a corner), and
/// the outline moves by less than kMinFixtureEdge (the height of the corner cut off at
/// vertex j is at most |v_j - v_j+1|), well inside Box2D's polygon skin (b2_polygonRadius,
/// 4 times more). Breakage makes such edges: 0.016-0.02 mm measured on the reduced BE test.
std::vector<Vec2> merge_close_vertices(std::vector<Vec2> v)
{
  for (bool merged = true; merged && v.size() >= 3;)
  {
    merged = false;
    const std::size_t n = v.size();
    for (std::size_t k = 0; k < n; ++k)
    {
      const std::size_t next = (k + 1) % n;
      if ((v[next] - v[k]).norm() > kMinFixtureEdge)
        continue;
      // Area of the corner cut off by dropping vertex j: the triangle (j - 1, j, j + 1).
      auto corner = [&](std::size_t j)
      { return std::abs(cross(v[j] - v[(j + n - 1) % n], v[(j + 1) % n] - v[j])); };
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(corner(k) <= corner(next) ? k : next));
      merged = true;
      break;
    }
  }
  return v;
}

inline Vec2 perp(const Vec2& v)
{
  return Vec2(-v.y(), v.x());
}
inline double polygon_area(const std::vector<Vec2>& v)
{
  double a2 = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k)
    a2 += cross(v[k] - v[0], v[(k + 1) % v.size()] - v[0]);
  return 0.5 * a2;
}
} // namespace

static_assert(static_cast<float>(kBox2dPolygonSkin) == b2_polygonRadius &&
                  static_cast<float>(kBox2dLinearSlop) == b2_linearSlop,
              "the Box2D constants in box2d_engine.h must match this Box2D build");

Box2dUnits Box2dUnits::for_scene(double length_scale, double first_density, double thickness)
{
  Box2dUnits u;
  u.length = length_scale;
  u.mass = u.length * u.length / (first_density * thickness);
  return u;
}

std::vector<std::vector<Vec2>> box2d_convex_pieces(const ConvexPolygon& polygon,
                                                   std::size_t max_vertices)
{
  require(max_vertices >= 3, "a convex piece needs at least 3 vertices", "", kWhere);
  const std::vector<Vec2>& v = polygon.vertices();
  const std::size_t n = v.size();
  if (n <= max_vertices)
    return {v};
  // Fan triangles (0, k, k + 1), k = 1 .. n - 2, grouped into consecutive runs: a run of
  // triangles k0 .. k1 is the convex polygon 0, k0, ..., k1 + 1 (a sub-polygon of a convex
  // polygon is convex). Runs as even as possible, so that no piece is a sliver.
  const std::size_t triangles = n - 2, per_piece = max_vertices - 2;
  const std::size_t pieces = (triangles + per_piece - 1) / per_piece;
  std::vector<std::vector<Vec2>> out;
  std::size_t k = 1;
  for (std::size_t p = 0; p < pieces; ++p)
  {
    const std::size_t count = triangles / pieces + (p < triangles % pieces ? 1 : 0);
    std::vector<Vec2> piece{v[0]};
    for (std::size_t q = k; q <= k + count; ++q)
      piece.push_back(v[q]);
    k += count;
    out.push_back(std::move(piece));
  }
  return out;
}

Box2dEngineDef Box2dEngineDef::from_scene(const SceneDef& scene)
{
  return Box2dEngineDef{scene.dem, scene.effects, scene.materials};
}

// ---------------------------------------------------------------------------------------
// The state behind the interface. Per-slot data in arrays (a free slot has alive == 0).

struct Box2dEngine::Impl final : public b2ContactListener
{
  /// One Box2D contact (fixture pair) of the last step that carried a normal impulse.
  struct ContactRecord
  {
    std::uint32_t a = 0, b = 0; ///< slots; the force acts on b, its opposite on a
    Vec2 point{0.0, 0.0};       ///< m
    Vec2 force{0.0, 0.0};       ///< N, on b
    double normal_force = 0.0;  ///< N
  };

  explicit Impl(const Box2dEngineDef& d);

  std::uint32_t slot_of(ParticleId id) const;
  Vec2 position(std::uint32_t i) const;
  Vec2 velocity(std::uint32_t i) const;
  void refresh_time_step();
  void PostSolve(b2Contact* contact, const b2ContactImpulse* impulse) override;
  void update_ring();
  void drive_ring();
  void drive_walls();
  Mat2 stress_sum() const;
  double enclosed_area() const;
  void world_vertices(std::uint32_t i, std::vector<Vec2>& out) const;

  Box2dEngineDef def;
  Box2dUnits units;
  b2World world{b2Vec2(0.0f, 0.0f)};
  double friction = 0.0;
  double dt = 0.0;
  double m_min = 0.0;
  std::int64_t cycles = 0;
  std::size_t n_alive = 0;

  std::vector<b2Body*> body;
  std::vector<std::uint32_t> generation;
  std::vector<unsigned char> alive, fixed, smooth;
  std::vector<int> material;
  std::vector<double> area, mass_si;
  std::vector<std::uint32_t> vertex_begin, vertex_count;
  std::vector<Vec2> local_vertices; ///< m, body frame (centroid at the origin), double
  std::vector<Vec2> contact_force;  ///< N, sum of contact forces of the last step, per slot
  std::vector<std::uint32_t> free_slots;

  std::vector<ContactRecord> records;           ///< of the last step
  mutable std::vector<std::uint64_t> pair_keys; ///< scratch for counting contacts

  BoundaryType boundary = BoundaryType::none;
  Mat2 gradient = Mat2::Zero();
  std::vector<unsigned char> on_ring, was_on_ring;
  std::vector<Vec2> ring_polygon;
  /// m, how far each boundary particle lags behind its prescribed position (the ring's
  /// spring extension), and N, the ring's force on it in the last step.
  std::vector<Vec2> ring_lag, ring_force;
  Vec2 ring_centre{0.0, 0.0};
  int steps_since_ring = 0;
  std::uint32_t walls[4] = {0, 0, 0, 0};
  double wall_half[4] = {0.0, 0.0, 0.0, 0.0}; ///< m, half thickness of each wall
  /// m, where the gradient puts each wall's inner face (x for left/right, y for bottom/top);
  /// the wall follows it on a spring (see drive_walls).
  double wall_target[4] = {0.0, 0.0, 0.0, 0.0};
  double wall_stiffness[4] = {0.0, 0.0, 0.0, 0.0}; ///< N/m
  double wall_damping[4] = {0.0, 0.0, 0.0, 0.0};   ///< N s/m
  std::vector<Vec2> hull_points;
  std::vector<std::uint32_t> hull_owner;
  std::vector<std::size_t> hull, hull_order;

  /// Particles whose Box2D outline merged vertices, and the largest relative area lost.
  std::size_t n_merged = 0;
  double max_merged_area = 0.0;

  Mat2 stress_accumulator = Mat2::Zero();
  int stress_steps = 0;
};

Box2dEngine::Impl::Impl(const Box2dEngineDef& d) : def(d)
{
  const DemDef& dem = def.dem;
  require(!def.materials.empty(), "no material is defined", "add a [[material]]", kWhere);
  require(dem.thickness > 0.0, "the thickness must be positive", "set dem.thickness_m", kWhere);
  require(dem.time_step_safety > 0.0 && dem.time_step_safety <= 1.0,
          "the time-step safety factor must be in (0, 1]",
          "use dem.time_step_safety = 0.2 (the default)", kWhere);
  require(dem.normal_stiffness > 0.0,
          "the normal stiffness must be positive (Box2D uses it only for the time step)",
          "set dem.normal_stiffness_n_m, e.g. 2e7 (Table 2)", kWhere);
  require(dem.box2d_velocity_iterations >= 1 && dem.box2d_position_iterations >= 1,
          "Box2D needs at least one velocity and one position iteration",
          "set dem.box2d_velocity_iterations = 8 and dem.box2d_position_iterations = 3", kWhere);
  require(dem.box2d_length_scale > 0.0, "the Box2D length scale must be positive",
          "set dem.box2d_length_scale, e.g. 50", kWhere);
  units =
      Box2dUnits::for_scene(dem.box2d_length_scale, def.materials.front().density, dem.thickness);
  world.SetAllowSleeping(false);
  world.SetContinuousPhysics(false);
  world.SetWarmStarting(true);
  world.SetContactListener(this);
  if (def.effects.gravity)
  {
    const Vec2 g = def.effects.gravity->acceleration * units.length;
    world.SetGravity(b2Vec2(static_cast<float>(g.x()), static_cast<float>(g.y())));
  }
  if (def.effects.friction)
    friction = def.effects.friction->coefficient;
}

std::uint32_t Box2dEngine::Impl::slot_of(ParticleId id) const
{
  require(id.index < alive.size() && alive[id.index] && generation[id.index] == id.generation,
          "particle " + std::to_string(id.index) + "." + std::to_string(id.generation) +
              " does not exist (removed or never added)",
          "use the ids returned by add_particle or apply_breakage", kWhere);
  return id.index;
}

Vec2 Box2dEngine::Impl::position(std::uint32_t i) const
{
  const b2Vec2& p = body[i]->GetPosition();
  return Vec2(p.x, p.y) / units.length;
}

Vec2 Box2dEngine::Impl::velocity(std::uint32_t i) const
{
  const b2Vec2& v = body[i]->GetLinearVelocity();
  return Vec2(v.x, v.y) / units.velocity();
}

void Box2dEngine::Impl::refresh_time_step()
{
  // The polygon engine's rule, so that both take the same steps (see the header).
  dt = m_min > 0.0 ? def.dem.time_step_safety * std::sqrt(m_min / def.dem.normal_stiffness) : 0.0;
}

void Box2dEngine::Impl::PostSolve(b2Contact* contact, const b2ContactImpulse* impulse)
{
  if (dt <= 0.0)
    return;
  double pn = 0.0, pt = 0.0;
  for (int k = 0; k < impulse->count; ++k)
  {
    pn += impulse->normalImpulses[k];
    pt += impulse->tangentImpulses[k];
  }
  if (!(pn > 0.0))
    return;
  b2WorldManifold wm;
  contact->GetWorldManifold(&wm);
  const int n_points = contact->GetManifold()->pointCount;
  Vec2 point = Vec2::Zero();
  for (int k = 0; k < n_points && k < impulse->count; ++k)
    point += static_cast<double>(impulse->normalImpulses[k]) * Vec2(wm.points[k].x, wm.points[k].y);
  point /= pn;
  const Vec2 n(wm.normal.x, wm.normal.y);
  const Vec2 t(n.y(), -n.x()); // Box2D's tangent, b2Cross(normal, 1)
  const double to_force = 1.0 / (units.impulse() * dt);
  ContactRecord r;
  r.a = static_cast<std::uint32_t>(contact->GetFixtureA()->GetBody()->GetUserData().pointer - 1);
  r.b = static_cast<std::uint32_t>(contact->GetFixtureB()->GetBody()->GetUserData().pointer - 1);
  r.point = point / units.length;
  r.force = (pn * n + pt * t) * to_force;
  r.normal_force = pn * to_force;
  contact_force[r.b] += r.force;
  contact_force[r.a] -= r.force;
  records.push_back(r);
}

void Box2dEngine::Impl::world_vertices(std::uint32_t i, std::vector<Vec2>& out) const
{
  const RigidTransform t{body[i]->GetAngle(), position(i)};
  out.resize(vertex_count[i]);
  for (std::uint32_t k = 0; k < vertex_count[i]; ++k)
    out[k] = t.apply(local_vertices[vertex_begin[i] + k]);
}

// ---------------------------------------------------------------------------------------
// Particles

Box2dEngine::Box2dEngine(const Box2dEngineDef& def) : impl_(std::make_unique<Impl>(def)) {}

Box2dEngine::~Box2dEngine() = default;

const Box2dUnits& Box2dEngine::units() const
{
  return impl_->units;
}

ParticleId Box2dEngine::add_particle(const ParticleDef& def)
{
  Impl& s = *impl_;
  require(def.material >= 0 && def.material < static_cast<int>(s.def.materials.size()),
          "particle material index " + std::to_string(def.material) + " is not defined", "",
          kWhere);
  const ConvexPolygon& shape = def.shape;
  const Box2dUnits& u = s.units;
  const Vec2 c = shape.centroid();

  // The fixtures first, so that a shape Box2D cannot take is refused before anything changes.
  // Vertices Box2D would weld are merged first (named in substitutions()), unless that
  // leaves no area.
  std::vector<Vec2> outline;
  double shortest = 1e300;
  for (std::size_t k = 0; k < shape.n_vertices(); ++k)
  {
    outline.push_back((shape.vertices()[k] - c) * u.length);
    shortest = std::min(
        shortest, (shape.vertices()[(k + 1) % shape.n_vertices()] - shape.vertices()[k]).norm());
  }
  outline = merge_close_vertices(std::move(outline));
  const double shape_area = shape.area() * u.length * u.length;
  const double lost =
      outline.size() >= 3 ? 1.0 - polygon_area(outline) / shape_area : 1.0; // relative
  require(outline.size() >= 3 && lost < 1.0,
          "a particle has an edge of " + std::to_string(shortest * 1e3) +
              " mm, shorter than Box2D's welding distance (" +
              std::to_string(kMinFixtureEdge / u.length * 1e3) +
              " mm), and is a sliver that merging its close vertices would flatten",
          "use dem.engine = \"polygon\" for such fine shapes, or raise "
          "effects.breakage.min_fragment_fraction",
          kWhere);
  std::vector<b2PolygonShape> fixtures;
  for (const std::vector<Vec2>& piece : box2d_convex_pieces(ConvexPolygon(outline)))
  {
    b2Vec2 v[b2_maxPolygonVertices];
    for (std::size_t k = 0; k < piece.size(); ++k)
      v[k].Set(static_cast<float>(piece[k].x()), static_cast<float>(piece[k].y()));
    b2PolygonShape ps;
    ps.Set(v, static_cast<int>(piece.size()));
    fixtures.push_back(ps);
  }

  std::uint32_t i;
  if (!s.free_slots.empty())
  {
    // Reuse the lowest free slot (deterministic), with a new generation.
    const auto lowest = std::min_element(s.free_slots.begin(), s.free_slots.end());
    i = *lowest;
    *lowest = s.free_slots.back();
    s.free_slots.pop_back();
  }
  else
  {
    i = static_cast<std::uint32_t>(s.alive.size());
    s.body.push_back(nullptr);
    s.generation.push_back(0);
    s.alive.push_back(0);
    s.fixed.push_back(0);
    s.smooth.push_back(0);
    s.material.push_back(0);
    s.area.push_back(0.0);
    s.mass_si.push_back(0.0);
    s.vertex_begin.push_back(0);
    s.vertex_count.push_back(0);
    s.contact_force.emplace_back(0.0, 0.0);
    s.on_ring.push_back(0);
    s.was_on_ring.push_back(0);
    s.ring_lag.emplace_back(0.0, 0.0);
    s.ring_force.emplace_back(0.0, 0.0);
  }
  const MaterialDef& m = s.def.materials[static_cast<std::size_t>(def.material)];
  b2BodyDef bd;
  bd.type = def.fixed ? b2_kinematicBody : b2_dynamicBody;
  bd.position.Set(static_cast<float>(c.x() * u.length), static_cast<float>(c.y() * u.length));
  bd.angle = 0.0f;
  const Vec2 v = def.velocity * u.velocity();
  bd.linearVelocity.Set(static_cast<float>(v.x()), static_cast<float>(v.y()));
  bd.angularVelocity = static_cast<float>(def.angular_velocity / u.time);
  bd.allowSleep = false;
  bd.awake = true;
  bd.userData.pointer = static_cast<std::uintptr_t>(i) + 1;
  b2Body* b = s.world.CreateBody(&bd);
  // Box2D density: mass per Box2D unit area = rho t M / L^2.
  const double density = m.density * s.def.dem.thickness * u.mass / (u.length * u.length);
  for (const b2PolygonShape& ps : fixtures)
  {
    b2FixtureDef fd;
    fd.shape = &ps;
    fd.density = static_cast<float>(density);
    fd.friction = static_cast<float>(s.friction);
    fd.restitution = 0.0f;
    b->CreateFixture(&fd);
  }
  if (!def.fixed)
  {
    // The exact shape's mass and inertia about its centroid (the body origin), not the sums
    // over the fixtures (which differ by float rounding, and by the merged corners).
    b2MassData md;
    md.mass = static_cast<float>(m.density * shape.area() * s.def.dem.thickness * u.mass);
    md.center.SetZero();
    md.I = static_cast<float>(m.density * s.def.dem.thickness * shape.polar_moment() * u.inertia());
    b->SetMassData(&md);
  }
  if (outline.size() < shape.n_vertices())
  {
    ++s.n_merged;
    s.max_merged_area = std::max(s.max_merged_area, lost);
  }

  s.body[i] = b;
  s.alive[i] = 1;
  s.fixed[i] = def.fixed ? 1 : 0;
  s.smooth[i] = 0;
  s.material[i] = def.material;
  s.area[i] = shape.area();
  s.mass_si[i] = m.density * shape.area() * s.def.dem.thickness;
  s.on_ring[i] = 0;
  s.ring_lag[i].setZero();
  s.ring_force[i].setZero();
  s.contact_force[i].setZero();
  s.vertex_begin[i] = static_cast<std::uint32_t>(s.local_vertices.size());
  s.vertex_count[i] = static_cast<std::uint32_t>(shape.n_vertices());
  for (const Vec2& p : shape.vertices())
    s.local_vertices.push_back(p - c);
  ++s.n_alive;
  if (!def.fixed && (s.m_min == 0.0 || s.mass_si[i] < s.m_min))
  {
    s.m_min = s.mass_si[i];
    s.refresh_time_step();
  }
  return ParticleId{i, s.generation[i]};
}

void Box2dEngine::remove_particle(ParticleId id)
{
  Impl& s = *impl_;
  const std::uint32_t i = s.slot_of(id);
  s.world.DestroyBody(s.body[i]);
  s.body[i] = nullptr;
  s.alive[i] = 0;
  s.on_ring[i] = 0;
  ++s.generation[i];
  s.free_slots.push_back(i);
  --s.n_alive;
  // Forget the last step's contacts of i (they no longer exist).
  s.records.erase(std::remove_if(s.records.begin(), s.records.end(),
                                 [i](const Impl::ContactRecord& r)
                                 { return r.a == i || r.b == i; }),
                  s.records.end());
  // Compact the vertex pool when more than half of it is garbage.
  std::size_t live = 0;
  for (std::uint32_t k = 0; k < s.alive.size(); ++k)
    if (s.alive[k])
      live += s.vertex_count[k];
  if (2 * live < s.local_vertices.size())
  {
    std::vector<Vec2> local;
    local.reserve(2 * live);
    for (std::uint32_t k = 0; k < s.alive.size(); ++k)
    {
      if (!s.alive[k])
        continue;
      const std::uint32_t b = s.vertex_begin[k];
      s.vertex_begin[k] = static_cast<std::uint32_t>(local.size());
      for (std::uint32_t v = 0; v < s.vertex_count[k]; ++v)
        local.push_back(s.local_vertices[b + v]);
    }
    s.local_vertices.swap(local);
  }
  if (!s.fixed[i] && s.mass_si[i] <= s.m_min)
  {
    s.m_min = 0.0;
    for (std::uint32_t k = 0; k < s.alive.size(); ++k)
      if (s.alive[k] && !s.fixed[k] && (s.m_min == 0.0 || s.mass_si[k] < s.m_min))
        s.m_min = s.mass_si[k];
    s.refresh_time_step();
  }
}

bool Box2dEngine::alive(ParticleId id) const
{
  const Impl& s = *impl_;
  return id.index < s.alive.size() && s.alive[id.index] && s.generation[id.index] == id.generation;
}

std::size_t Box2dEngine::n_particles() const
{
  return impl_->n_alive;
}

double Box2dEngine::time_step() const
{
  return impl_->dt;
}

double Box2dEngine::mass(ParticleId id) const
{
  return impl_->body[impl_->slot_of(id)]->GetMass() / impl_->units.mass;
}

double Box2dEngine::moment_of_inertia(ParticleId id) const
{
  // GetInertia() is about the body origin (the polygon's centroid); Box2D's own centre of
  // mass is the same point to float precision, so no parallel-axis term is needed.
  const b2Body* b = impl_->body[impl_->slot_of(id)];
  const b2Vec2 lc = b->GetLocalCenter();
  const double about_centre = b->GetInertia() - b->GetMass() * b2Dot(lc, lc);
  return about_centre / impl_->units.inertia();
}

std::size_t Box2dEngine::n_fixtures(ParticleId id) const
{
  std::size_t n = 0;
  for (const b2Fixture* f = impl_->body[impl_->slot_of(id)]->GetFixtureList(); f; f = f->GetNext())
    ++n;
  return n;
}

void Box2dEngine::set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity)
{
  Impl& s = *impl_;
  b2Body* b = s.body[s.slot_of(id)];
  const Vec2 v = velocity * s.units.velocity();
  b->SetLinearVelocity(b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())));
  b->SetAngularVelocity(static_cast<float>(angular_velocity / s.units.time));
}

void Box2dEngine::set_friction_coefficient(double mu)
{
  Impl& s = *impl_;
  require(s.def.effects.friction.has_value(),
          "friction is changed, but the scene does not declare [effects.friction]",
          "declare [effects.friction] in the scene", kWhere);
  require(mu >= 0.0 && std::isfinite(mu), "the friction coefficient must be >= 0", "", kWhere);
  s.friction = mu;
  for (std::uint32_t i = 0; i < s.alive.size(); ++i)
    if (s.alive[i] && !s.smooth[i])
      for (b2Fixture* f = s.body[i]->GetFixtureList(); f; f = f->GetNext())
        f->SetFriction(static_cast<float>(mu));
  // Existing contacts keep the friction mixed at their creation unless reset.
  for (b2Contact* c = s.world.GetContactList(); c; c = c->GetNext())
    c->ResetFriction();
}

ConvexPolygon Box2dEngine::shape(ParticleId id) const
{
  std::vector<Vec2> v;
  impl_->world_vertices(impl_->slot_of(id), v);
  return ConvexPolygon(std::move(v));
}

// ---------------------------------------------------------------------------------------
// Stepping

void Box2dEngine::step(int n_cycles)
{
  Impl& s = *impl_;
  require(n_cycles >= 0, "step: negative number of cycles", "", kWhere);
  if (n_cycles > 0)
  {
    require(s.dt > 0.0, "the Box2D engine has no free particle to set its time step by",
            "add particles before stepping", kWhere);
    s.stress_accumulator.setZero();
    s.stress_steps = 0;
  }
  const float dt = static_cast<float>(s.dt * s.units.time);
  for (int k = 0; k < n_cycles; ++k)
  {
    if (s.boundary == BoundaryType::rubber_ring && ++s.steps_since_ring >= kRingRefreshSteps)
      s.update_ring();
    if (s.boundary == BoundaryType::servo_walls)
      s.drive_walls();
    if (s.boundary == BoundaryType::rubber_ring)
      s.drive_ring();
    s.records.clear();
    for (Vec2& f : s.contact_force)
      f.setZero();
    s.world.Step(dt, s.def.dem.box2d_velocity_iterations, s.def.dem.box2d_position_iterations);
    s.stress_accumulator += s.stress_sum();
    ++s.stress_steps;
    ++s.cycles;
  }
}

void Box2dEngine::Impl::drive_ring()
{
  // Each boundary particle follows its prescribed motion, the homogeneous velocity field of
  // the gradient in both directions (as in the polygon engine), on a spring of k_n and a
  // critical damper (see the header). Its rotation stays free.
  const double k = def.dem.normal_stiffness;
  for (std::uint32_t i = 0; i < alive.size(); ++i)
  {
    if (!alive[i] || !on_ring[i] || fixed[i])
      continue;
    const Vec2 dv = gradient * (position(i) - ring_centre) - velocity(i);
    ring_lag[i] += dv * dt;
    const Vec2 f = k * ring_lag[i] + 2.0 * std::sqrt(k * mass_si[i]) * dv;
    ring_force[i] = f;
    const Vec2 fb = f * units.force();
    body[i]->ApplyForceToCenter(b2Vec2(static_cast<float>(fb.x()), static_cast<float>(fb.y())),
                                true);
  }
}

// ---------------------------------------------------------------------------------------
// Reports

void Box2dEngine::contact_loads(std::vector<ContactLoad>& out) const
{
  const Impl& s = *impl_;
  const std::size_t first = out.size();
  for (const Impl::ContactRecord& r : s.records)
  {
    const ParticleId a{r.a, s.generation[r.a]}, b{r.b, s.generation[r.b]};
    out.push_back({a, b, r.point, -r.force});
    out.push_back({b, a, r.point, r.force});
  }
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                   [](const ContactLoad& x, const ContactLoad& y)
                   { return x.particle < y.particle; });
}

void Box2dEngine::particle_states(std::vector<ParticleState>& out) const
{
  const Impl& s = *impl_;
  for (std::uint32_t i = 0; i < s.alive.size(); ++i)
    if (s.alive[i])
    {
      ParticleState st;
      st.id = ParticleId{i, s.generation[i]};
      st.position = s.position(i);
      st.angle = s.body[i]->GetAngle();
      st.velocity = s.velocity(i);
      st.angular_velocity = s.body[i]->GetAngularVelocity() * s.units.time;
      st.material = s.material[i];
      st.on_boundary = s.on_ring[i] != 0;
      st.fixed = s.fixed[i] != 0;
      out.push_back(st);
    }
}

void Box2dEngine::apply_breakage(const std::vector<BreakageEvent>& events,
                                 std::vector<ParticleId>& children)
{
  Impl& s = *impl_;
  // Reason: as the polygon engine; children from rubble::split add up to 1e-12.
  constexpr double kAreaMismatch = 1e-9;
  for (const BreakageEvent& e : events)
  {
    const std::uint32_t p = s.slot_of(e.parent);
    const double parent_area = s.area[p];
    require(std::abs(e.child_a.area() + e.child_b.area() - parent_area) <=
                kAreaMismatch * parent_area,
            "a breakage event's children do not add up to the parent's area",
            "make the children with rubble::split of the parent's current shape", kWhere);
    const Vec2 x = s.position(p), v = s.velocity(p);
    const double w = s.body[p]->GetAngularVelocity() * s.units.time;
    const int material = s.material[p];
    const bool fixed = s.fixed[p] != 0;
    remove_particle(e.parent);
    for (const ConvexPolygon* child : {&e.child_a, &e.child_b})
    {
      const Vec2 r = child->centroid() - x;
      children.push_back(add_particle(ParticleDef{*child, material, v + w * perp(r), w, fixed}));
    }
  }
}

Mat2 Box2dEngine::Impl::stress_sum() const
{
  Mat2 sum = Mat2::Zero();
  if (boundary == BoundaryType::rubber_ring)
  {
    // The stress the ring applies, as in the polygon engine: sum over boundary particles p
    // of (x_p - c) (x) R_p, with R_p = -f_p the reaction to the contact forces f_p on p
    // (Love-Weber on the boundary, from the PostSolve impulses). The ring's springs balance
    // f_p up to the boundary particles' inertia, which the 25-step average removes.
    for (std::uint32_t i = 0; i < alive.size(); ++i)
      if (alive[i] && !fixed[i] && on_ring[i])
        sum -= (position(i) - ring_centre) * contact_force[i].transpose();
    return sum;
  }
  if (boundary == BoundaryType::servo_walls)
  {
    // The stress the walls apply: the average-stress theorem, sum over the wall contacts of
    // (x_c - c) (x) f on the grain. Not the sum over all contacts: rigid contacts can hold
    // self-equilibrated impulses that warm starting keeps from step to step (a locked-in
    // prestress of the indeterminate rigid network, measured at 1.1 MPa in a sample whose
    // walls asked for 1 MPa and were moving away); they cancel on the boundary.
    const Vec2 c(0.5 * (position(walls[0]).x() + position(walls[1]).x()),
                 0.5 * (position(walls[2]).y() + position(walls[3]).y()));
    for (const ContactRecord& r : records)
    {
      const bool wall_a = smooth[r.a] != 0, wall_b = smooth[r.b] != 0;
      if (wall_a && !wall_b)
        sum += (r.point - c) * r.force.transpose(); // r.force acts on b, the grain
      else if (wall_b && !wall_a)
        sum -= (r.point - c) * r.force.transpose();
    }
    return sum;
  }
  for (const ContactRecord& r : records)
  {
    if (!fixed[r.b])
      sum += (r.point - position(r.b)) * r.force.transpose();
    if (!fixed[r.a])
      sum -= (r.point - position(r.a)) * r.force.transpose();
  }
  return sum;
}

AssemblyStress Box2dEngine::assembly_stress() const
{
  const Impl& s = *impl_;
  const Mat2 sum =
      s.stress_steps > 0 ? Mat2(s.stress_accumulator / s.stress_steps) : s.stress_sum();
  const double area = s.enclosed_area();
  AssemblyStress out;
  if (area <= 0.0)
    return out;
  out.tensor = -0.5 * (sum + sum.transpose()) / (area * s.def.dem.thickness);
  const double m = 0.5 * out.tensor.trace();
  const double r = std::sqrt(0.25 * std::pow(out.tensor(0, 0) - out.tensor(1, 1), 2) +
                             out.tensor(0, 1) * out.tensor(0, 1));
  out.sigma_1 = m + r;
  out.sigma_2 = m - r;
  return out;
}

DemDiagnostics Box2dEngine::diagnostics() const
{
  const Impl& s = *impl_;
  DemDiagnostics d;
  d.cycles = s.cycles;
  // Contacts: body pairs that carried a normal force in the last step (a multi-fixture body
  // may touch a neighbour with several fixtures: counted once).
  s.pair_keys.clear();
  double normal = 0.0;
  for (const Impl::ContactRecord& r : s.records)
  {
    s.pair_keys.push_back((static_cast<std::uint64_t>(std::min(r.a, r.b)) << 32) |
                          std::max(r.a, r.b));
    normal += r.normal_force;
  }
  std::sort(s.pair_keys.begin(), s.pair_keys.end());
  d.n_contacts = static_cast<std::size_t>(std::unique(s.pair_keys.begin(), s.pair_keys.end()) -
                                          s.pair_keys.begin());
  std::size_t n_free = 0;
  double resultant = 0.0;
  for (std::uint32_t i = 0; i < s.alive.size(); ++i)
    if (s.alive[i] && !s.fixed[i])
    {
      ++n_free;
      const b2Body* b = s.body[i];
      const double m = b->GetMass() / s.units.mass;
      const double inertia = b->GetInertia() / s.units.inertia();
      const double w = b->GetAngularVelocity() * s.units.time;
      d.kinetic_energy += 0.5 * m * s.velocity(i).squaredNorm() + 0.5 * inertia * w * w;
      Vec2 f = s.contact_force[i];
      if (s.def.effects.gravity)
        f += m * s.def.effects.gravity->acceleration;
      if (s.on_ring[i])
        f += s.ring_force[i];
      resultant += f.norm();
    }
  if (n_free > 0)
    d.coordination_number = 2.0 * static_cast<double>(d.n_contacts) / n_free;
  if (normal > 0.0 && n_free > 0)
    d.unbalanced_force_ratio = (resultant / n_free) / (normal / s.records.size());
  return d;
}

std::vector<std::string> Box2dEngine::substitutions() const
{
  const Impl& s = *impl_;
  std::vector<std::string> out;
  out.push_back("contact law: Box2D's rigid non-penetration contacts (sequential impulses, "
                "resting polygons 0.015-0.02 Box2D units apart) replace the overlap-area law; "
                "dem.normal_stiffness_n_m only sets "
                "the time step (safety x sqrt(m_min / k_n), as the polygon engine)");
  if (s.n_merged > 0)
    out.push_back("shapes: " + std::to_string(s.n_merged) +
                  " particle(s) had vertices closer than Box2D's welding distance; their Box2D "
                  "fixtures merge them (the outline moves by less than that distance; largest "
                  "area change " +
                  std::to_string(100.0 * s.max_merged_area) +
                  " %), their mass, inertia and reported shape are the exact ones");
  if (s.def.effects.friction)
    out.push_back("effects.friction: Coulomb friction in Box2D's contact solver; there is no "
                  "tangential spring (dem.tangential_stiffness_n_m is not used)");
  if (s.def.effects.local_damping)
    out.push_back("effects.local_damping: Box2D has no Cundall local damping; not applied, "
                  "its substitute is restitution 0 (perfectly inelastic contacts)");
  if (s.boundary == BoundaryType::rubber_ring)
    out.push_back("boundary rubber_ring: boundary particles follow the prescribed velocity "
                  "field on a spring of dem.normal_stiffness_n_m with a critical damper, not "
                  "rigidly (a rigid prescription of rigid grains makes the stress chatter)");
  if (s.boundary == BoundaryType::servo_walls)
    out.push_back("boundary servo_walls: each wall follows its prescribed motion on a spring of "
                  "dem.normal_stiffness_n_m x face length / sample width (a chain of contacts "
                  "across the sample) with a critical damper, not rigidly (kinematic walls on "
                  "rigid grains make the stress chatter)");
  if (s.def.effects.viscous_damping)
    out.push_back("effects.viscous_damping: Box2D has no contact dashpot; not applied, its "
                  "substitute is restitution 0 (perfectly inelastic contacts)");
  return out;
}

// ---------------------------------------------------------------------------------------
// Boundaries

double Box2dEngine::Impl::enclosed_area() const
{
  if (boundary == BoundaryType::rubber_ring)
    return ring_polygon.size() >= 3 ? polygon_area(ring_polygon) : 0.0;
  if (boundary == BoundaryType::servo_walls)
  {
    const double left = position(walls[0]).x() + wall_half[0];
    const double right = position(walls[1]).x() - wall_half[1];
    const double bottom = position(walls[2]).y() + wall_half[2];
    const double top = position(walls[3]).y() - wall_half[3];
    return (right - left) * (top - bottom);
  }
  std::vector<Vec2> points, v;
  for (std::uint32_t i = 0; i < alive.size(); ++i)
    if (alive[i] && !fixed[i])
    {
      world_vertices(i, v);
      points.insert(points.end(), v.begin(), v.end());
    }
  std::vector<std::size_t> h, order;
  convex_hull(points, h, order);
  return hull_area(points, h);
}

void Box2dEngine::set_boundary(BoundaryType type)
{
  Impl& s = *impl_;
  require(s.boundary == BoundaryType::none, "the boundary is already set",
          "set the boundary once, before the first stage", kWhere);
  require(s.n_alive > 0, "a boundary needs particles to enclose", "add the particles first",
          kWhere);
  s.boundary = type;
  if (type == BoundaryType::rubber_ring)
    s.update_ring();
  else if (type == BoundaryType::servo_walls)
  {
    Box2 b{Vec2::Constant(1e300), Vec2::Constant(-1e300)};
    std::vector<Vec2> v;
    for (std::uint32_t i = 0; i < s.alive.size(); ++i)
      if (s.alive[i] && !s.fixed[i])
      {
        s.world_vertices(i, v);
        for (const Vec2& p : v)
        {
          b.lower = b.lower.cwiseMin(p);
          b.upper = b.upper.cwiseMax(p);
        }
      }
    const double t = b.extent().maxCoeff();
    const double x0 = b.lower.x(), x1 = b.upper.x(), y0 = b.lower.y(), y1 = b.upper.y();
    auto wall = [&](double a, double c, double d, double e)
    {
      return add_particle(
                 {ConvexPolygon({{a, c}, {d, c}, {d, e}, {a, e}}), 0, {0.0, 0.0}, 0.0, true})
          .index;
    };
    s.walls[0] = wall(x0 - t, y0 - t, x0, y1 + t); // left
    s.walls[1] = wall(x1, y0 - t, x1 + t, y1 + t); // right
    s.walls[2] = wall(x0 - t, y0 - t, x1 + t, y0); // bottom
    s.walls[3] = wall(x0 - t, y1, x1 + t, y1 + t); // top
    // Each wall: a dynamic body (no rotation, no gravity) of the mass of a row of grains
    // along its face, pulled towards its target by a critically damped spring: k_n per grain
    // along the face, each a chain of contacts in series across the sample (see the header:
    // velocity-controlled walls on rigid contacts make the stress chatter, and stiffer
    // springs make the stage runner's servo oscillate).
    double mass_sum = 0.0, diameter_sum = 0.0;
    int n_free = 0;
    for (std::uint32_t i = 0; i < s.alive.size(); ++i)
      if (s.alive[i] && !s.fixed[i])
      {
        mass_sum += s.mass_si[i];
        diameter_sum += std::sqrt(4.0 * s.area[i] / 3.14159265358979323846);
        ++n_free;
      }
    const double d_mean = diameter_sum / n_free, m_mean = mass_sum / n_free;
    const double face[4] = {y1 - y0, y1 - y0, x1 - x0, x1 - x0};
    const double across[4] = {x1 - x0, x1 - x0, y1 - y0, y1 - y0};
    const double inner[4] = {x0, x1, y0, y1};
    for (int k = 0; k < 4; ++k)
    {
      s.wall_half[k] = 0.5 * t;
      s.wall_target[k] = inner[k];
      const std::uint32_t w = s.walls[k];
      s.smooth[w] = 1;
      b2Body* wb = s.body[w];
      for (b2Fixture* f = wb->GetFixtureList(); f; f = f->GetNext())
      {
        f->SetFriction(0.0f);
        b2Filter filter = f->GetFilterData();
        filter.groupIndex = -1; // the walls overlap at the corners: never collide
        f->SetFilterData(filter);
      }
      const double grains = std::max(1.0, face[k] / d_mean);
      const double chain = std::max(1.0, across[k] / d_mean);
      const double mass = grains * m_mean;
      s.wall_stiffness[k] = grains * s.def.dem.normal_stiffness / chain;
      s.wall_damping[k] = 2.0 * std::sqrt(s.wall_stiffness[k] * mass);
      wb->SetType(b2_dynamicBody);
      wb->SetFixedRotation(true);
      wb->SetGravityScale(0.0f);
      b2MassData md;
      md.mass = static_cast<float>(mass * s.units.mass);
      md.center.SetZero();
      md.I = 0.0f;
      wb->SetMassData(&md);
    }
  }
}

void Box2dEngine::set_boundary_velocity_gradient(const Mat2& velocity_gradient)
{
  require(velocity_gradient.allFinite(), "the boundary velocity gradient is not finite", "",
          kWhere);
  impl_->gradient = velocity_gradient;
}

void Box2dEngine::Impl::update_ring()
{
  steps_since_ring = 0;
  hull_points.clear();
  hull_owner.clear();
  std::vector<Vec2>& v = ring_polygon; // scratch until rebuilt below
  for (std::uint32_t i = 0; i < alive.size(); ++i)
  {
    was_on_ring[i] = on_ring[i];
    on_ring[i] = 0;
    if (!alive[i] || fixed[i])
      continue;
    world_vertices(i, v);
    for (const Vec2& p : v)
    {
      hull_points.push_back(p);
      hull_owner.push_back(i);
    }
  }
  convex_hull(hull_points, hull, hull_order);
  for (std::size_t h : hull)
    on_ring[hull_owner[h]] = 1;
  // A particle that leaves the ring forgets its spring; one that stays keeps its lag; one
  // that joins starts with the spring that balances the contact forces it carries (the
  // reaction a prescribed particle would feel), so that a refresh does not jolt the ring.
  const double stiffness = def.dem.normal_stiffness;
  for (std::uint32_t i = 0; i < alive.size(); ++i)
    if (!on_ring[i])
    {
      ring_lag[i].setZero();
      ring_force[i].setZero();
    }
    else if (!was_on_ring[i])
    {
      ring_force[i] = -contact_force[i];
      ring_lag[i] = ring_force[i] / stiffness;
    }

  // The boundary: the convex polygon through the boundary particles' centres.
  hull_points.clear();
  hull_owner.clear();
  for (std::uint32_t i = 0; i < alive.size(); ++i)
    if (alive[i] && on_ring[i])
    {
      hull_points.push_back(position(i));
      hull_owner.push_back(i);
    }
  convex_hull(hull_points, hull, hull_order);
  ring_polygon.clear();
  for (std::size_t h : hull)
    ring_polygon.push_back(hull_points[h]);
  double a2 = 0.0;
  Vec2 m = Vec2::Zero(), mean = Vec2::Zero();
  for (const Vec2& p : hull_points)
    mean += p;
  if (!hull_points.empty())
    mean /= static_cast<double>(hull_points.size());
  const std::size_t n = ring_polygon.size();
  for (std::size_t k = 0; k < n; ++k)
  {
    const Vec2 p = ring_polygon[k] - mean, q = ring_polygon[(k + 1) % n] - mean;
    const double c = cross(p, q);
    a2 += c;
    m += c * (p + q);
  }
  ring_centre = a2 > 0.0 ? Vec2(mean + m / (3.0 * a2)) : mean;
}

void Box2dEngine::Impl::drive_walls()
{
  // The targets move with the velocity gradient about their centre.
  const Vec2 c(0.5 * (wall_target[0] + wall_target[1]), 0.5 * (wall_target[2] + wall_target[3]));
  double v_target[4];
  for (int k = 0; k < 4; ++k)
  {
    const bool vertical = k < 2; // left, right: move along x
    v_target[k] = vertical ? (gradient * Vec2(wall_target[k] - c.x(), 0.0)).x()
                           : (gradient * Vec2(0.0, wall_target[k] - c.y())).y();
    wall_target[k] += v_target[k] * dt;
  }
  const double inner[4] = {
      position(walls[0]).x() + wall_half[0], position(walls[1]).x() - wall_half[1],
      position(walls[2]).y() + wall_half[2], position(walls[3]).y() - wall_half[3]};
  for (int k = 0; k < 4; ++k)
  {
    b2Body* b = body[walls[k]];
    const bool vertical = k < 2;
    const Vec2 v = velocity(walls[k]);
    const double vn = vertical ? v.x() : v.y();
    // Spring and critical damper towards the target, along the wall's normal only.
    const double f =
        wall_stiffness[k] * (wall_target[k] - inner[k]) + wall_damping[k] * (v_target[k] - vn);
    const float fb = static_cast<float>(f * units.force());
    const float vb = static_cast<float>(vn * units.velocity());
    b->SetLinearVelocity(vertical ? b2Vec2(vb, 0.0f) : b2Vec2(0.0f, vb));
    b->ApplyForceToCenter(vertical ? b2Vec2(fb, 0.0f) : b2Vec2(0.0f, fb), true);
  }
}

BoundaryState Box2dEngine::boundary_state() const
{
  const Impl& s = *impl_;
  BoundaryState b;
  b.type = s.boundary;
  if (s.boundary == BoundaryType::none)
    return b;
  double solid = 0.0;
  if (s.boundary == BoundaryType::servo_walls)
  {
    const double left = s.position(s.walls[0]).x() + s.wall_half[0];
    const double right = s.position(s.walls[1]).x() - s.wall_half[1];
    const double bottom = s.position(s.walls[2]).y() + s.wall_half[2];
    const double top = s.position(s.walls[3]).y() - s.wall_half[3];
    b.polygon = {{left, bottom}, {right, bottom}, {right, top}, {left, top}};
    b.n_boundary_particles = 4;
    for (std::uint32_t i = 0; i < s.alive.size(); ++i)
      if (s.alive[i] && !s.fixed[i])
        solid += s.area[i];
  }
  else
  {
    b.polygon = s.ring_polygon;
    if (s.ring_polygon.size() < 3)
      return b;
    // Inner particles count whole; boundary particles by their part inside the polygon.
    // Box2D's polygons do not overlap (they rest a skin apart): nothing to subtract.
    const ConvexPolygon ring(s.ring_polygon);
    Overlap o;
    std::vector<Vec2> v;
    for (std::uint32_t i = 0; i < s.alive.size(); ++i)
    {
      if (!s.alive[i] || s.fixed[i])
        continue;
      if (!s.on_ring[i])
        solid += s.area[i];
      else
      {
        ++b.n_boundary_particles;
        s.world_vertices(i, v);
        const ConvexPolygon p(v);
        intersect(p, ring, o);
        solid += o.area;
      }
    }
  }
  b.measure_polygon();
  b.solid_area = solid;
  return b;
}

} // namespace rubble::dem
