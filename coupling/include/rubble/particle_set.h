#pragma once
/// @file
/// Turns a ParticleSetDef into particles: the paper's generator, or an explicit list.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/scene_def.h"

#include <vector>

namespace rubble
{

struct ParticleSet
{
  std::vector<ConvexPolygon> shapes; ///< world coordinates, m
  std::vector<int> material;         ///< index into SceneDef::materials, per particle
  std::vector<int> type;             ///< generator type template, -1 for explicit particles
  double region_diameter = 0.0;      ///< m, placement circle (0 for explicit particles)
  long placement_attempts = 0;       ///< positions tried by the generator
};

/// Builds the particles of `scene` with randomness from `scene.seed`. Deterministic.
/// Throws rubble::Error when the generator cannot place the particles.
ParticleSet build_particle_set(const SceneDef& scene);

} // namespace rubble
