#include "doubles/fake_dem_engine.h"

#include "rubble/error.h"

#include <algorithm>

namespace rubble::testing
{

ParticleId FakeDemEngine::add_particle(const ParticleDef& def)
{
  std::uint32_t index;
  if (!free_.empty())
  {
    // Reuse the lowest free slot, with a new generation.
    std::sort(free_.begin(), free_.end(), std::greater<>());
    index = free_.back();
    free_.pop_back();
  }
  else
  {
    index = static_cast<std::uint32_t>(slots_.size());
    slots_.emplace_back();
  }
  Slot& s = slots_[index];
  s.shape = def.shape;
  s.state = ParticleState{};
  s.state.id = ParticleId{index, s.generation};
  s.state.position = def.shape.centroid();
  s.state.velocity = def.velocity;
  s.state.angular_velocity = def.angular_velocity;
  s.state.material = def.material;
  ++n_alive_;
  return s.state.id;
}

void FakeDemEngine::remove_particle(ParticleId id)
{
  require(alive(id), "remove_particle: the particle is not alive", "", "FakeDemEngine");
  Slot& s = slots_[id.index];
  s.shape.reset();
  ++s.generation;
  free_.push_back(id.index);
  --n_alive_;
}

bool FakeDemEngine::alive(ParticleId id) const
{
  return id.index < slots_.size() && slots_[id.index].shape &&
         slots_[id.index].generation == id.generation;
}

const FakeDemEngine::Slot& FakeDemEngine::slot(ParticleId id) const
{
  require(alive(id), "the particle is not alive", "", "FakeDemEngine");
  return slots_[id.index];
}

void FakeDemEngine::step(int n_cycles)
{
  // Free rigid motion, exactly: translate and rotate each shape about its centroid.
  for (Slot& s : slots_)
  {
    if (!s.shape)
      continue;
    const double t = dt_ * n_cycles;
    const Vec2 c = s.shape->centroid();
    const double dtheta = s.state.angular_velocity * t;
    const RigidTransform about_c{dtheta, c - RigidTransform{dtheta, {0, 0}}.apply(c) +
                                             s.state.velocity * t};
    s.shape = s.shape->transformed(about_c);
    s.state.position = s.shape->centroid();
    s.state.angle += dtheta;
  }
  steps_ += n_cycles;
}

void FakeDemEngine::contact_loads(std::vector<ContactLoad>& out) const
{
  std::vector<ContactLoad> loads;
  for (const Scripted& c : scripted_)
    if (alive(c.a) && alive(c.b))
    {
      loads.push_back({c.a, c.b, c.point, c.force});
      loads.push_back({c.b, c.a, c.point, -c.force});
    }
  std::stable_sort(loads.begin(), loads.end(),
                   [](const ContactLoad& x, const ContactLoad& y)
                   { return x.particle < y.particle; });
  out.insert(out.end(), loads.begin(), loads.end());
}

void FakeDemEngine::particle_states(std::vector<ParticleState>& out) const
{
  for (const Slot& s : slots_)
    if (s.shape)
      out.push_back(s.state);
}

ConvexPolygon FakeDemEngine::shape(ParticleId id) const
{
  return *slot(id).shape;
}

double FakeDemEngine::mass(ParticleId id) const
{
  return density_ * slot(id).shape->area() * thickness_;
}

void FakeDemEngine::apply_breakage(const std::vector<BreakageEvent>& events,
                                   std::vector<ParticleId>& children)
{
  for (const BreakageEvent& e : events)
  {
    const Slot& parent = slot(e.parent);
    const ParticleState p = parent.state;
    const Vec2 c = parent.shape->centroid();
    remove_particle(e.parent);
    for (const ConvexPolygon* child : {&e.child_a, &e.child_b})
    {
      // Rigid-body velocity field of the parent at the child's centroid.
      const Vec2 r = child->centroid() - c;
      ParticleDef def{*child, p.material, p.velocity + p.angular_velocity * Vec2(-r.y(), r.x()),
                      p.angular_velocity};
      children.push_back(add_particle(def));
    }
  }
}

DemDiagnostics FakeDemEngine::diagnostics() const
{
  DemDiagnostics d;
  d.cycles = steps_;
  for (const Slot& s : slots_)
    if (s.shape)
    {
      const double m = density_ * s.shape->area() * thickness_;
      const double j = density_ * s.shape->polar_moment() * thickness_;
      d.kinetic_energy += 0.5 * m * s.state.velocity.squaredNorm() +
                          0.5 * j * s.state.angular_velocity * s.state.angular_velocity;
    }
  return d;
}

void FakeDemEngine::set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity)
{
  require(alive(id), "set_velocity: the particle is not alive", "", "FakeDemEngine");
  slots_[id.index].state.velocity = velocity;
  slots_[id.index].state.angular_velocity = angular_velocity;
}

void FakeDemEngine::script_contact(ParticleId a, ParticleId b, const Vec2& point,
                                   const Vec2& force_on_a)
{
  scripted_.push_back({a, b, point, force_on_a});
}

} // namespace rubble::testing
