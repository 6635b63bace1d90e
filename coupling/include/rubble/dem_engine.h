#pragma once
/// @file
/// The contract of a DEM engine (implemented in dem_backend/: "polygon", "box2d").
///
/// Lifecycle:
///  1. construct from a DemDef and the declared effects (the backend registry does this);
///  2. add_particle() for every particle, and set_boundary();
///  3. repeat: step(n) ... contact_loads() / particle_states() / assembly_stress();
///     apply_breakage() between steps;
///  4. destroy.
///
/// Units: SI. Lengths m, forces N, masses kg, time s. A 2D engine works per `thickness`
/// (DemDef::thickness): masses are density * area * thickness, and forces are the forces on
/// the whole thickness.
///
/// Virtual calls are coarse (per step, per batch of events): never per contact.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/particle_id.h"
#include "rubble/scene_def.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rubble
{

class StateWriter;
class StateReader;

/// What is needed to add one particle.
struct ParticleDef
{
  ConvexPolygon shape;           ///< world coordinates at creation
  int material = 0;              ///< index into SceneDef::materials
  Vec2 velocity{0.0, 0.0};       ///< m/s, of the centroid
  double angular_velocity = 0.0; ///< rad/s
  /// A fixed (kinematic) particle has infinite mass: forces do not move it, it moves only
  /// with the velocity it is given (floors, walls, prescribed boundary particles).
  bool fixed = false;
};

/// The state of one particle, as reported after a step.
struct ParticleState
{
  ParticleId id;
  Vec2 position{0.0, 0.0};       ///< m, centroid
  double angle = 0.0;            ///< rad, rotation since creation
  Vec2 velocity{0.0, 0.0};       ///< m/s
  double angular_velocity = 0.0; ///< rad/s
  int material = 0;
  bool on_boundary = false; ///< a boundary particle (never broken, paper §4)
  bool fixed = false;       ///< a fixed particle (floor, wall): not part of the assembly
};

/// One contact force acting on a particle. A contact between two particles appears twice,
/// once for each, with opposite forces at the same point.
struct ContactLoad
{
  ParticleId particle;  ///< the particle the force acts on
  ParticleId partner;   ///< the other particle, or kWallPartner
  Vec2 point{0.0, 0.0}; ///< m, world coordinates
  Vec2 force{0.0, 0.0}; ///< N, world frame, on `particle`
  /// m, the length of the contact: for overlapping polygons the chord between the two points
  /// where their boundaries cross; 0 for a point contact or an engine that does not know.
  double length = 0.0;
};

/// Replace `parent` by two particles (a crack reached its boundary).
/// Post: the children inherit the parent's material and rigid-body velocity field.
struct BreakageEvent
{
  ParticleId parent;
  ConvexPolygon child_a; ///< world coordinates
  ConvexPolygon child_b; ///< world coordinates
};

/// The boundary of the assembly and what it encloses.
struct BoundaryState
{
  BoundaryType type = BoundaryType::none;
  /// m, counter-clockwise: through the boundary particles' centres (rubber ring), or the
  /// inner faces of the walls (servo walls). Empty without a boundary.
  std::vector<Vec2> polygon;
  double area = 0.0;     ///< m^2, of the polygon
  double width = 0.0;    ///< m, horizontal extent of the polygon
  double height = 0.0;   ///< m, vertical extent of the polygon
  Vec2 centre{0.0, 0.0}; ///< m, centroid of the polygon
  /// m^2, area of the particles inside the polygon, overlaps counted once
  double solid_area = 0.0;
  std::size_t n_boundary_particles = 0;

  /// Void area over solid area inside the boundary (0 without a boundary).
  double void_ratio() const { return solid_area > 0.0 ? (area - solid_area) / solid_area : 0.0; }
  /// Sets area, centre, width and height from `polygon` (for engines). @pre not empty.
  void measure_polygon();
};

/// Scalar measures of the state of an assembly.
struct DemDiagnostics
{
  std::size_t n_contacts = 0;       ///< particle-particle contacts with overlap
  double coordination_number = 0.0; ///< 2 contacts / particles (free particles)
  double kinetic_energy = 0.0;      ///< J, translation and rotation of free particles
  /// Mean resultant force on free particles over mean contact normal force (0 when static).
  double unbalanced_force_ratio = 0.0;
  std::int64_t cycles = 0; ///< time steps taken since construction
  /// m, mean interpenetration depth of the touching particle pairs (0: none, or an engine that
  /// does not know); over the grain size, the error of the penalty contacts.
  double mean_overlap = 0.0;
};

/// Average stress of the assembly (Love-Weber, sum of f (x) l over the area), Pa.
/// Compression positive, as in soil mechanics. sigma_1 >= sigma_2 are its principal values.
/// The area is the boundary's when there is one, else the convex envelope of the particles.
/// An engine may average it over the steps of its last step() call (the polygon engine does).
struct AssemblyStress
{
  Mat2 tensor = Mat2::Zero();
  double sigma_1 = 0.0;
  double sigma_2 = 0.0;
};

class DemEngine
{
public:
  virtual ~DemEngine() = default;

  /// The registry name ("polygon", "box2d").
  virtual std::string_view name() const = 0;

  /// @post the particle exists with a fresh id; its mass is density * area * thickness.
  virtual ParticleId add_particle(const ParticleDef& def) = 0;
  /// @pre `id` is alive. @post it and all its contacts are gone; `id` becomes stale.
  virtual void remove_particle(ParticleId id) = 0;
  /// True if `id` refers to a particle that exists (not removed, generation matches).
  virtual bool alive(ParticleId id) const = 0;
  virtual std::size_t n_particles() const = 0;

  /// Advance `n_cycles` time steps of time_step() each.
  virtual void step(int n_cycles) = 0;
  /// s, the step in use (critical step times the safety factor).
  virtual double time_step() const = 0;

  /// Appends the current contact loads, grouped by particle in increasing id order.
  virtual void contact_loads(std::vector<ContactLoad>& out) const = 0;
  /// Appends the state of every particle, in increasing id order.
  virtual void particle_states(std::vector<ParticleState>& out) const = 0;
  /// The current shape of a particle, world coordinates. @pre alive(id).
  virtual ConvexPolygon shape(ParticleId id) const = 0;

  /// Applies a batch of breakage events in order and appends the two child ids of each
  /// event to `children` (child_a then child_b).
  /// @pre every parent is alive; each child's area is positive and the two add up to the
  ///      parent's area. @post parents are removed; no contact refers to them.
  virtual void apply_breakage(const std::vector<BreakageEvent>& events,
                              std::vector<ParticleId>& children) = 0;

  virtual AssemblyStress assembly_stress() const = 0;
  virtual DemDiagnostics diagnostics() const = 0;

  /// Sets the velocity of a particle (for fixed particles: the velocity they move with).
  /// @pre alive(id).
  virtual void set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity) = 0;
  /// Changes the Coulomb friction coefficient of every contact (e.g. lowered while
  /// compacting). @pre the scene declared [effects.friction]; mu >= 0.
  virtual void set_friction_coefficient(double mu) = 0;

  /// Builds the boundary around the current assembly: the rubber ring (boundary particles
  /// found on the convex envelope, re-found as the assembly deforms) or four fixed walls
  /// placed against the assembly's bounding box. @pre no boundary was set before.
  virtual void set_boundary(BoundaryType type) = 0;
  /// The boundary moves with the velocity field v = L (x - centre), L in 1/s, extension
  /// positive (L = -rate * I compresses isotropically). Rubber ring: prescribes the velocity
  /// of each boundary particle (both directions; rotation free); walls: each wall's velocity.
  virtual void set_boundary_velocity_gradient(const Mat2& velocity_gradient) = 0;
  virtual BoundaryState boundary_state() const = 0;

  /// What the engine does instead of something the scene asks for and it cannot simulate,
  /// one sentence each ("effects.local_damping: ..."), for summary.json. An engine refuses
  /// (rubble::Error) what it has no substitute for. Empty: everything is as declared.
  virtual std::vector<std::string> substitutions() const { return {}; }
  /// Worker threads for stepping (<= 0: every core). Results must not depend on it.
  /// Default: the engine steps on one thread.
  virtual void set_threads(int /*n*/) {}

  /// @name Checkpoints (state_io.h)
  /// Writes what the engine needs to continue bit for bit from here, and reads it back into
  /// an engine made from the same definition (and nothing added to it yet): stepping the
  /// restored engine gives the same states, contacts and stresses as stepping this one.
  /// Between steps only. Default: the engine cannot be checkpointed (rubble::Error).
  /// @{
  virtual void save_state(StateWriter& out) const;
  virtual void restore_state(StateReader& in);
  /// @}
};

} // namespace rubble
