#pragma once
/// @file
/// The DEM interface on Box2D 2.4 (scene name "box2d"), to cross-check the polygon engine.
///
/// Box2D is a rigid-body engine: contacts are non-penetration constraints solved by
/// sequential impulses (no contact stiffness), friction is Coulomb's at the solver, and its
/// numbers are float. This adapter keeps rubble's side in double (shapes, masses, reports)
/// and converts at the boundary with Box2D:
///
/// Units inside the Box2D world (Box2dUnits):
/// - length: 1 m = dem.box2d_length_scale Box2D units (default 50), so that the paper's
///   35-57 mm grains are 1.75-2.85 units, inside the 0.1-10 units for which Box2D's
///   tolerances are tuned. Box2D gives every polygon a skin of b2_polygonRadius = 0.01 units
///   and lets skins overlap by up to b2_linearSlop = 0.005 units, so resting polygons stand
///   0.015-0.02 units apart: 0.3-0.4 mm at 50 units/m, 1 % of a 40 mm grain (at 20 units/m
///   it was 2 %, and the settled column's packing fraction was lower by about 0.03);
/// - mass: chosen so that the first material's areal density (density x thickness, kg/m^2)
///   is 1 Box2D mass unit per unit area; 1 kg = L^2 / (rho_0 t) mass units;
/// - time is not scaled (s); so velocity scales as L, force and impulse as M L, torque as
///   M L^2, and gravity as L.
///
/// Shapes: the body's origin is the polygon's centroid. A polygon with more than
/// b2_maxPolygonVertices (8) vertices becomes several convex fixtures on one body, a fan of
/// pieces of at most 8 vertices about vertex 0 (box2d_convex_pieces); pieces with edges
/// shorter than Box2D welds (0.5 b2_linearSlop) or with no area are refused with an error.
/// Mass and inertia are Box2D's sums over the fixtures (equal to density x area x thickness
/// and density x thickness x J_polar to float precision; see the tests).
///
/// What Box2D does and what it cannot do (each listed by substitutions()):
/// - contact law: rigid contacts; dem.normal_stiffness_n_m and tangential_stiffness_n_m are
///   no stiffness here. The time step follows the polygon engine's rule,
///   dt = time_step_safety x sqrt(m_min / k_n), so that both engines take the same number of
///   steps per simulated second and the stage runner's checks every 25 cycles mean the same
///   strain increments;
/// - [effects.friction]: Coulomb friction in the contact solver (no tangential spring);
/// - [effects.local_damping] (Cundall) and [effects.viscous_damping]: Box2D has neither; the
///   substitute is restitution 0 (perfectly inelastic impacts) with no other damping;
/// - sleeping is off, restitution 0, continuous collision off (steps are far below the
///   grains' size), warm starting on. Iterations: dem.box2d_velocity_iterations and
///   dem.box2d_position_iterations.
///
/// Contact loads: Box2D's PostSolve impulses of each step divided by dt; one load per Box2D
/// contact (a pair of fixtures), at the impulse-weighted mean of its manifold points.
///
/// Boundaries, as the polygon engine (the same interface and the same measurements). Rigid
/// contacts have no compliance, so a rigid velocity prescription of a jammed packing is
/// ill-posed (the stress then jumps between 0.1 and 4 MPa from one check to the next,
/// measured on the reduced biaxial test); the substitute ties each boundary body to its
/// prescribed motion by a spring and a critical damper:
/// - rubber ring: boundary particles are the owners of the convex envelope's vertices,
///   re-found every 25 steps (the stage runner's check interval), and the boundary is the
///   polygon through their centres, as in the polygon engine, which prescribes their whole
///   velocity, the homogeneous field of the velocity gradient. Here each follows that field
///   in both directions on a spring of k_n and a critical damper; its rotation is free. A
///   particle that joins the ring starts with the spring force that balances its contact
///   forces, one that leaves it loses its spring;
/// - servo walls: four frictionless rectangles that move along their normals. Each is a
///   dynamic body of the mass of a row of grains along its face, pulled towards its target
///   position (which moves with the velocity gradient) by a critically damped spring of the
///   stiffness of the contacts it stands for: k_n per grain along the face, in series over
///   the grains across the sample (k_n x face length / sample width). Stiffer springs (k_n
///   per grain along the face, without the chain) made the boundary 20-40 times stiffer
///   than the assembly the stage runner's servo assumes, and the stress alternated by
///   +-8 % between checks (a limit cycle of the servo), so that the hydrostatic stage never
///   came within its 1 % tolerance. The boundary reported is where the walls are.
/// The assembly stress is Love-Weber from the contact forces (PostSolve impulses / dt) in
/// its boundary form, as the polygon engine: with the ring, sum over the boundary particles p
/// of -(x_p - c) (x) f_p, f_p the contact forces on p; with walls, sum over the wall
/// contacts of (x_c - c) (x) f on the grain. In a static state both equal the sum over all
/// contacts (the average-stress theorem, tested); the sum over all contacts is not used
/// because rigid contacts can hold self-equilibrated impulses that warm starting keeps from
/// step to step. Without a boundary it is Love-Weber over all contacts,
/// sum (x_c - x_p) (x) f / A.
/// All are averaged over the steps of the last step() call.

#include "rubble/dem_engine.h"
#include "rubble/scene_def.h"

#include <memory>
#include <string>
#include <vector>

namespace rubble::dem
{

/// Box2D's polygon skin (b2_polygonRadius) and allowed skin overlap (b2_linearSlop), in
/// Box2D units: resting polygons are between 2 skins less the slop and 2 skins apart.
inline constexpr double kBox2dPolygonSkin = 0.01;
inline constexpr double kBox2dLinearSlop = 0.005;

/// Box2D's largest number of polygon vertices (b2_maxPolygonVertices).
inline constexpr std::size_t kBox2dMaxPolygonVertices = 8;

/// The conversion factors between SI (rubble) and the Box2D world: a quantity in Box2D units
/// is the SI value times the factor.
struct Box2dUnits
{
  double length = 50.0; ///< Box2D units per m (DemDef::box2d_length_scale)
  double mass = 1.0;    ///< Box2D mass units per kg
  double time = 1.0;    ///< not scaled
  double velocity() const { return length / time; }
  double force() const { return mass * length / (time * time); }
  double impulse() const { return mass * length / time; }
  double torque() const { return mass * length * length / (time * time); }
  double inertia() const { return mass * length * length; }

  /// The units for a scene: `length_scale` units per m, and the first material's
  /// density x thickness becomes 1 mass unit per unit area.
  static Box2dUnits for_scene(double length_scale, double first_density, double thickness);
};

/// The convex pieces (each counter-clockwise, at most `max_vertices` vertices, >= 3) that
/// make up `polygon`: a fan about vertex 0, the n - 2 fan triangles shared out evenly over
/// ceil((n - 2) / (max_vertices - 2)) pieces. One piece (the polygon) when n <= max_vertices.
std::vector<std::vector<Vec2>>
box2d_convex_pieces(const ConvexPolygon& polygon,
                    std::size_t max_vertices = kBox2dMaxPolygonVertices);

/// What the Box2D engine is built from.
struct Box2dEngineDef
{
  DemDef dem;
  EffectsDef effects;
  std::vector<MaterialDef> materials{MaterialDef{}};

  static Box2dEngineDef from_scene(const SceneDef& scene);
};

class Box2dEngine final : public DemEngine
{
public:
  /// Throws rubble::Error for invalid parameters.
  explicit Box2dEngine(const Box2dEngineDef& def);
  ~Box2dEngine() override;
  Box2dEngine(const Box2dEngine&) = delete;
  Box2dEngine& operator=(const Box2dEngine&) = delete;

  std::string_view name() const override { return "box2d"; }
  ParticleId add_particle(const ParticleDef& def) override;
  void remove_particle(ParticleId id) override;
  bool alive(ParticleId id) const override;
  std::size_t n_particles() const override;
  void step(int n_cycles) override;
  double time_step() const override;
  void contact_loads(std::vector<ContactLoad>& out) const override;
  void particle_states(std::vector<ParticleState>& out) const override;
  ConvexPolygon shape(ParticleId id) const override;
  void apply_breakage(const std::vector<BreakageEvent>& events,
                      std::vector<ParticleId>& children) override;
  AssemblyStress assembly_stress() const override;
  DemDiagnostics diagnostics() const override;
  void set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity) override;
  void set_friction_coefficient(double mu) override;
  void set_boundary(BoundaryType type) override;
  void set_boundary_velocity_gradient(const Mat2& velocity_gradient) override;
  BoundaryState boundary_state() const override;
  std::vector<std::string> substitutions() const override;

  /// Mass (kg) and moment of inertia about the centroid (kg m^2), as Box2D computed them
  /// from the fixtures, converted back to SI. @pre alive(id), not fixed.
  double mass(ParticleId id) const;
  double moment_of_inertia(ParticleId id) const;
  /// Number of Box2D fixtures (convex pieces) of a particle.
  std::size_t n_fixtures(ParticleId id) const;
  const Box2dUnits& units() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace rubble::dem
