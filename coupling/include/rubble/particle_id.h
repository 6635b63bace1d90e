#pragma once
/// @file
/// Stable particle handles. Breakage destroys particles and creates new ones; a handle keeps
/// a generation counter so that a stale handle to a removed particle is detected, never
/// silently aliased to the particle that reuses its slot (as Box2D v3's b2BodyId).

#include <cstdint>
#include <functional>

namespace rubble
{

struct ParticleId
{
  std::uint32_t index = UINT32_MAX; ///< slot in the engine's arrays
  std::uint32_t generation = 0;     ///< incremented each time the slot is reused

  bool valid() const noexcept { return index != UINT32_MAX; }
  friend bool operator==(ParticleId a, ParticleId b)
  {
    return a.index == b.index && a.generation == b.generation;
  }
  friend bool operator!=(ParticleId a, ParticleId b) { return !(a == b); }
  friend bool operator<(ParticleId a, ParticleId b)
  {
    return a.index != b.index ? a.index < b.index : a.generation < b.generation;
  }
};

/// The partner of a contact with a boundary wall rather than a particle.
inline constexpr ParticleId kWallPartner{UINT32_MAX - 1, 0};

} // namespace rubble
