#pragma once
/// @file
/// Shared by the boundary tests of both DEM engines: a small generated sample, and the
/// Love-Weber stress summed over all contacts, which a static assembly's boundary stress must
/// equal (the average-stress theorem).

#include "rubble/dem_engine.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/scene_def.h"

#include <vector>

namespace rubble::testing
{

/// Adds `count` grains of 35-57 mm (the paper's grading bounds), placed loosely at a solid
/// fraction of 0.35, from the generator's default shapes and a fixed seed.
inline void add_small_sample(DemEngine& e, int count = 60, std::uint64_t seed = 5)
{
  Random random(seed);
  const auto types = make_shape_types(ShapeDef{}, random);
  const auto diameters = sample_diameters({{0.035, 0.0}, {0.057, 1.0}}, count, random);
  PlacementDef place;
  place.solid_fraction = 0.35;
  for (const ConvexPolygon& p : generate_assembly(types, diameters, place, random).particles)
    e.add_particle({p, 0, {0, 0}, 0});
}

/// A scene for the small sample: contacts of 2e8 N/m, friction 0.5, compaction to e = 0.36
/// (as the BD scenes) at friction 0.05, then hydrostatic loading to `pressure` (Pa). The
/// caller sets the boundary and what its engine needs (tolerances, damping).
inline SceneDef small_sample_scene(BoundaryType boundary, double pressure)
{
  SceneDef scene;
  scene.boundary.type = boundary;
  scene.dem.normal_stiffness = 2e8;
  scene.dem.tangential_stiffness = 2e8;
  scene.effects.friction = FrictionDef{0.5};
  StageDef compaction;
  compaction.name = "compaction";
  compaction.type = StageType::isotropic_compaction;
  compaction.strain_rate = 2.0;
  compaction.target_void_ratio = 0.36; // as the BD scenes; 60 grains jam near 0.32 in walls
  compaction.friction = 0.05;
  compaction.max_cycles = 40000;
  StageDef hydrostatic;
  hydrostatic.name = "hydrostatic";
  hydrostatic.type = StageType::hydrostatic;
  hydrostatic.pressure = pressure;
  hydrostatic.max_cycles = 40000;
  // The stress tests compare the boundary's stress with the contacts' in equilibrium: the
  // stage ends on a static state (the unbalanced-force ratio), not on a constant area.
  hydrostatic.area_rate_inertial_number = 0.0;
  scene.stages = {compaction, hydrostatic};
  return scene;
}

/// The Love-Weber sum over all contacts of the last step, -(1/(A t)) sym sum (x_c - x_p) (x) f
/// over the free particles p and their contacts c, compression positive.
inline Mat2 love_weber_all_contacts(const DemEngine& e, double area, double thickness)
{
  std::vector<ParticleState> states;
  e.particle_states(states);
  std::vector<Vec2> centre;
  std::vector<unsigned char> free;
  for (const ParticleState& s : states)
  {
    if (s.id.index >= centre.size())
    {
      centre.resize(s.id.index + 1, Vec2::Zero());
      free.resize(s.id.index + 1, 0);
    }
    centre[s.id.index] = s.position;
    free[s.id.index] = s.fixed ? 0 : 1;
  }
  std::vector<ContactLoad> loads;
  e.contact_loads(loads);
  Mat2 sum = Mat2::Zero();
  for (const ContactLoad& l : loads)
    if (l.particle.index < free.size() && free[l.particle.index])
      sum += (l.point - centre[l.particle.index]) * l.force.transpose();
  return -0.5 * (sum + sum.transpose()) / (area * thickness);
}

} // namespace rubble::testing
