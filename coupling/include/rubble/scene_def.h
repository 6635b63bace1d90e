#pragma once
/// @file
/// The definition of a scene: plain structs, SI units inside, defaults on every field.
///
/// These structs are what a simulation is built from; they know no file format. The scene
/// reader (adapters/) fills them from TOML, where each key carries its unit in its name
/// (`ucs_mpa`, `diameter_mm`) and is converted to SI here. `rubble help scene` lists every
/// key with its unit, default and range; the defaults it prints are read from these structs.
///
/// Optional effects are `std::optional`: an effect that a scene does not declare is absent,
/// and nothing of it is built or computed.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/geometry/particle_generator.h"

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rubble
{

/// A rock (or any) material. Table 2 of the paper gives the breakage defaults.
struct MaterialDef
{
  std::string name = "rock";
  double density = 2500.0;        ///< kg/m^3
  double youngs_modulus = 30.0e9; ///< Pa (Table 2 loses E; the 2D traction field does not need it)
  double poisson_ratio = 0.2;     ///< 1
  double ucs = 150.0e6;           ///< Pa, uniaxial compressive strength sigma_ci
  double hoek_brown_mi = 25.0;    ///< 1, Hoek-Brown m_i of the intact rock
  /// Pa m^0.5, mode-I fracture toughness K_Ic: sets the critical distance of crack growth
  /// (CrackGrowth::critical_distance). 0 (default): from the Hoek-Brown tensile strength
  /// sigma_t = ucs / m_i by Zhang's relation for rock, K_Ic = sigma_t / 6.88 m^-0.5.
  double fracture_toughness = 0.0;
};

/// One explicitly given particle.
struct ExplicitParticleDef
{
  std::vector<Vec2> vertices; ///< m, world coordinates
  std::string material;       ///< material name; empty means the particle set's material
};

enum class ParticleSource
{
  generator, ///< the paper's generator (ellipse polygons, grading, placement)
  explicit_list
};

/// Where the particles come from.
struct ParticleSetDef
{
  ParticleSource source = ParticleSource::generator;
  std::string material = "rock"; ///< material of generated particles
  int count = 200;               ///< number of generated particles
  ShapeDef shape;                ///< particle types
  /// Grading curve (mass passing against equivalent diameter). Default: uniform by mass
  /// between 35 and 57 mm, the paper's range (Fig. 12).
  std::vector<GradingPoint> grading{{0.035, 0.0}, {0.057, 1.0}};
  PlacementDef placement;
  std::vector<ExplicitParticleDef> explicit_particles;
};

enum class BoundaryType
{
  none,        ///< free particles (no boundary is built)
  rubber_ring, ///< the paper's boundary: convex envelope through the boundary particles
  servo_walls  ///< four rigid walls, servo-controlled (the usual DEM boundary)
};

struct BoundaryDef
{
  BoundaryType type = BoundaryType::none;
};

enum class StageType
{
  isotropic_compaction, ///< strain-controlled, to a target void ratio
  relax,                ///< no loading, until static
  hydrostatic,          ///< stress-controlled, to a pressure
  biaxial_shear         ///< vertical strain control at constant horizontal stress
};

/// One loading stage. Only the fields that apply to `type` are read from a scene.
struct StageDef
{
  std::string name;
  StageType type = StageType::relax;
  std::int64_t max_cycles = 1000000; ///< DEM cycles at most (all stages)
  double strain_rate = 0.01;         ///< 1/s (isotropic_compaction)
  double target_void_ratio = 0.3;    ///< 1 (isotropic_compaction)
  /// Friction coefficient during the stage (all stages), restored after it; < 0: the scene's.
  double friction = -1.0;
  /// 1, static when below (relax; hydrostatic with area_rate_inertial_number = 0)
  double unbalanced_force_ratio = 1e-3;
  double pressure = 1.0e6; ///< Pa (hydrostatic)
  /// 1 (hydrostatic): the stage ends when the stress is within stress_tolerance and the area
  /// is constant (the paper's protocol, §4): its rate in inertial-number form,
  /// |d ln A / dt| d sqrt(rho / p) (d the grains' mean equivalent diameter, rho the density,
  /// p the pressure), over a window of kConstantAreaWindow inertial times d sqrt(rho / p)
  /// after the stress first came within tolerance, is below this. 0: the stage ends on a
  /// static state instead (unbalanced_force_ratio).
  double area_rate_inertial_number = 5e-5;
  /// 1/s (hydrostatic): the servo's largest boundary strain rate, per direction. Reason for
  /// the default: it keeps the loading's inertial number, at the target pressure, below 1e-3
  /// at 0.5 MPa for the paper's 35-57 mm grains.
  double max_strain_rate = 0.2;
  double stress_tolerance = 0.01;    ///< 1, relative (hydrostatic, biaxial_shear)
  double confining_pressure = 1.0e6; ///< Pa (biaxial_shear)
  double axial_strain_rate = 0.01;   ///< 1/s (biaxial_shear)
  double max_axial_strain = 0.18;    ///< 1 (biaxial_shear)
};

/// The DEM engine and its numerical parameters (Table 2).
struct DemDef
{
  std::string engine = "polygon";      ///< "polygon" (ours) or "box2d" (cross-checks)
  double thickness = 1.0;              ///< m, out-of-plane thickness
  double normal_stiffness = 2.0e7;     ///< N/m
  double tangential_stiffness = 2.0e7; ///< N/m
  double time_step_safety = 0.2;       ///< 1, time step = safety * sqrt(m_min / k)
  /// 1, kappa = k_n / (p t), p the confining pressure of the biaxial stages, t the thickness;
  /// > 0 when the scene gave the stiffness this way (the reader then sets normal_stiffness
  /// = kappa p t, and tangential_stiffness = normal_stiffness unless given); 0: not given.
  double normal_stiffness_ratio = 0.0;
  /// 1, polygon engine only: mass scaling of fragments. A particle made by breakage that is
  /// lighter than fragment_mass_floor x m0, m0 the lightest free particle added before any
  /// breakage, moves with mass m0 (its density scaled up, its moment of inertia by the same
  /// factor), so breakage never shrinks the time step below the intact assembly's. A
  /// particle's inertial number grows as sqrt(mass), so at 1 no fragment is more dynamic than
  /// the lightest intact grain. 0: physical masses (the time step follows the smallest
  /// fragment).
  double fragment_mass_floor = 1.0;
  /// 1, polygon engine with the rubber ring only: the ring's stiffness as kappa_ring =
  /// k_ring / (p t), p the confining pressure of the biaxial stages. 0: the ring prescribes
  /// each boundary particle's velocity (the paper's rigid ring). > 0: each boundary particle
  /// moves by its forces and is pulled towards an anchor that moves with the ring's velocity
  /// field, by a spring of k_ring and a critical damper (a compliant ring). The reader sets
  /// ring_stiffness = kappa_ring p t.
  double ring_stiffness_ratio = 0.0;
  double ring_stiffness = 0.0; ///< N/m, k_ring (0: the rigid ring)
  /// Box2D engine only: velocity and position iterations of its contact solver per step
  /// (Box2D's recommended values).
  int box2d_velocity_iterations = 8;
  int box2d_position_iterations = 3;
  /// Box2D engine only: Box2D length units per metre (Box2dUnits). Box2D keeps a skin of
  /// 2 x 0.01 units between resting polygons, 0.4 mm at 50 units/m (1 % of a 40 mm grain).
  double box2d_length_scale = 50.0;
};

enum class ElementType
{
  q1, ///< FE_Q(1) on quadrilaterals (default)
  p1, ///< FE_SimplexP(1) on triangles (the paper's)
  q2, ///< FE_Q(2), accuracy option
  p2  ///< FE_SimplexP(2) on triangles, accuracy option
};
enum class MeshKind
{
  structured,
  unstructured
};
enum class SupportScheme
{
  statically_determinate, ///< the paper's: two contact points constrained
  inertia_relief          ///< three rigid-body constraints, independent of the contacts
};
enum class PlaneModel
{
  stress,
  strain
};

/// How a crack starts and grows in the XFEM solver (xfem_solver.h).
enum class CrackGrowth
{
  /// The Hoek-Brown criterion on the stress averaged over a disk of fixed physical radius
  /// (the critical distance from K_Ic; the theory of critical distances): objective.
  critical_distance,
  /// The paper's rule: initiation on one element's stress, growth on the average of the
  /// cells around the tip. Its averaging length is the element size, so it depends on the mesh.
  paper
};

/// What the XFEM solver does when a particle whose crack has stopped fails elsewhere.
enum class SecondFailure
{
  ignore, ///< the paper's one main crack: the particle keeps its crack (the case is counted)
  /// the other failure is analysed on its own, as if the stopped crack were closed: if its
  /// crack splits the particle, the particle breaks along it; otherwise it keeps its crack
  split
};

/// The crack solver and its numerical parameters.
struct CrackDef
{
  std::string solver = "xfem"; ///< "xfem" or "fem_line" (Bagherzadeh-Khalkhali)
  ElementType element = ElementType::q1;
  MeshKind mesh = MeshKind::structured;
  int target_elements = 120; ///< elements per particle (paper: about 120)
  SupportScheme support = SupportScheme::inertia_relief;
  PlaneModel plane = PlaneModel::stress;
  CrackGrowth growth = CrackGrowth::critical_distance;
  SecondFailure second_failure = SecondFailure::ignore; ///< critical_distance only
  /// MB: memory budget of the per-particle model cache (XfemSolver); 0 = unlimited. Least
  /// recently used models beyond it are dropped and rebuilt on demand (results unchanged).
  /// Reason for 3072: measured on 20,000 grains (BE 2 MPa to 2 %, docs/studies/scaling), it
  /// holds every model (~0.13 MB for a 120-cell grain, 19,898 built), so a round takes what it
  /// takes unlimited, and the run peaks at 3.3 GB, under 4 GB (unlimited: 5.1 GB, the models
  /// then keep their deal.II objects; 2048: 2.4 GB and 2.3x the time per round).
  int cache_mb = 3072;
};

struct GravityDef
{
  Vec2 acceleration{0.0, -9.81}; ///< m/s^2
};
struct FrictionDef
{
  double coefficient = 0.5; ///< 1, Coulomb (Table 2)
};
/// What Cundall's local damping opposes: a particle's velocity, or its velocity relative to
/// the homogeneous field the boundary imposes (v - L (x - c), and omega - the field's spin).
enum class DampingFrame
{
  absolute, ///< the velocity itself (Cundall's original form)
  field,    ///< the fluctuation about the boundary's field (YADE's form in deforming cells)
};
struct LocalDampingDef
{
  double coefficient = 0.7; ///< 1, Cundall's local non-viscous damping
  DampingFrame frame = DampingFrame::absolute;
};
struct ViscousDampingDef
{
  double ratio = 0.05; ///< 1, fraction of critical contact damping
};
/// The boundary length over which a contact force reaches the crack solver.
enum class ContactWidth
{
  /// |F| / (t sigma_ci): the contact flattens until its mean pressure is the rock's uniaxial
  /// compressive strength (the analysed particle's). Physical and independent of the DEM's
  /// contact stiffness.
  crushing,
  /// The overlap chord the DEM reports (ContactLoad::length); depends on the contact stiffness.
  overlap,
  point ///< 0: point loads
};

struct BreakageDef
{
  double interval_percent = 0.4; ///< DEM/XFEM interval, % of the total DEM cycles (paper: 0.4)
  double min_fragment_fraction = 0.01; ///< 1, smaller fragments are not split off
  /// m, equivalent diameter below which a particle is not analysed. Reason: fragments of
  /// fragments would otherwise shrink without end (a 120-grain test with UCS 10 MPa reached
  /// 1e-16 m^2), and with them the time step, which scales with sqrt(m_min). 5 mm is a
  /// seventh of the paper's smallest grain (35 mm) and still meshes into ~100 elements.
  double min_diameter = 0.005;
  ContactWidth contact_width = ContactWidth::crushing;
};

/// Physical effects. Absent means not simulated and not built.
struct EffectsDef
{
  std::optional<GravityDef> gravity;
  std::optional<FrictionDef> friction;
  std::optional<LocalDampingDef> local_damping;
  std::optional<ViscousDampingDef> viscous_damping;
  std::optional<BreakageDef> breakage;
};

struct OutputDef
{
  bool polygons = true; ///< write the particle polygons (CSV and VTK for ParaView)
  bool plots = true;    ///< write PNG plots (needs Debian's python3-matplotlib)
  /// Axial strains (1) of a biaxial shear at which the contact-force network is written.
  std::vector<double> force_network_strains{0.0, 0.05, 0.10, 0.15};
  /// m, apertures of the sieve set for the sieve analysis at the start and end of a run and
  /// Marsal's breakage factor Bg (in 2D: area as mass, equivalent-circle diameter as size).
  /// Default: the ISO 565 R20/3 principal sizes from 63 mm down to 4 mm (ratio sqrt 2),
  /// which bracket the paper's 35-57 mm grains and their fragments down to the breakage
  /// floor (BreakageDef::min_diameter, 5 mm). Empty: no sieve analysis.
  std::vector<double> sieve_sizes{0.063,  0.045, 0.0315, 0.0224, 0.016,
                                  0.0112, 0.008, 0.0056, 0.004};
  /// 1, radii of the concentric sub-circles (fractions of the sample's equivalent radius
  /// sqrt(area / pi), centred on the sample's centroid) whose average stress is sampled with
  /// the curves of a biaxial shear (the paper's Fig. 15-16). Empty: none.
  std::vector<double> sub_circle_radii{0.2, 0.4, 0.6, 0.8, 1.0};
  /// 1, axial strain between two frames of the particle trajectories of a biaxial shear
  /// (Fig. 17); the last frame is the end of the stage. 0: no trajectories.
  double trajectory_strain_step = 0.01;
};

/// A rock-specimen test, run by the crack solver alone (no DEM): the load grows in steps and
/// the crack grows (per the solver) until the specimen breaks or max_load is reached.
enum class SpecimenTest
{
  brazilian,   ///< ASTM D3967 disk (a regular polygon), loaded across a diameter (along y)
  triaxial,    ///< rectangle width x height: lateral pressure, then axial load (along y)
  uniaxial,    ///< rectangle, axial load (along y), with an optional pre-existing flaw
  simple_shear ///< rectangle: shear on the top (+x) and bottom (-x) faces, normal stress
};

/// A specimen scene ([specimen]). Loads are forces on the whole thickness; the load P of a
/// step is step x load_step. Lengths in m, stresses in Pa.
/// The most load steps a specimen run may take (max_load / load_step). Reason: each step is
/// at least one crack analysis, milliseconds at the smallest meshes, so 1e6 steps are hours;
/// beyond it a step count also stops fitting the loop's int on the way to 2^31.
inline constexpr double kMaxSpecimenLoadSteps = 1e6;

struct SpecimenDef
{
  SpecimenTest test = SpecimenTest::brazilian;
  std::string material = "rock"; ///< a MaterialDef name
  double thickness = 0.05;       ///< m, out of plane (Brazilian: t/D = 0.5 at D = 100 mm)
  // --- geometry ---
  double diameter = 0.1; ///< m, brazilian: circumscribed diameter of the disk polygon
  int disk_sides = 20;   ///< 1, brazilian: sides of the disk polygon (the paper: 20)
  /// rad, brazilian: turn of the disk polygon; 0 puts a vertex on the loaded diameter, pi/n
  /// the middle of a side (a flat under the jaws)
  double disk_rotation = 0.0;
  double width = 0.05; ///< m, triaxial, uniaxial, simple_shear (along x)
  double height = 0.1; ///< m, triaxial, uniaxial, simple_shear (along y)
  // --- loading ---
  double load_step = 1.0e3; ///< N, increment of the load P
  double max_load = 1.0e6;  ///< N, the run stops here if the specimen has not broken
  /// rad, brazilian: arc of contact of each jaw; each diametral force is spread uniformly
  /// over the boundary length arc x D / 2. 0: point loads. ISRM's curved jaws (radius 1.5 R)
  /// touch the disk over about 10 degrees at failure.
  double contact_arc = 10.0 * 3.14159265358979323846 / 180.0;
  double confining_pressure = 30.0e6; ///< Pa, triaxial: on both sides, held constant
  double normal_stress = 0.0;         ///< Pa, simple_shear: compression on top and bottom
  /// m, a pre-existing crack (a polyline, body frame: the specimen's centre at the origin);
  /// empty: intact
  std::vector<Vec2> flaw;
  /// m, points where the stress tensor is reported at every load step (uncracked, cracked)
  std::vector<Vec2> probes;
};

struct SceneDef
{
  std::string title;
  std::uint64_t seed = 1; ///< every random choice derives from it
  std::vector<MaterialDef> materials{MaterialDef{}};
  ParticleSetDef particles;
  BoundaryDef boundary;
  std::vector<StageDef> stages;
  DemDef dem;
  CrackDef crack;
  EffectsDef effects;
  OutputDef output;
  /// A rock-specimen test instead of a DEM run (absent: none).
  std::optional<SpecimenDef> specimen;

  /// Index of the material called `name`, or -1.
  int material_index(const std::string& name) const;

  /// Run with `strict = true`: a stage that misses its target or shears faster than the
  /// quasi-static limit ends the run with a nonzero status (the results are still written).
  bool strict = false;
  /// Where the scene came from (the file), and where each key was written (full key path,
  /// e.g. "specimen.probes_mm", -> "file:line:column" or "--set ..."), for checks after
  /// reading. Filled by the scene reader; empty for scenes built in code.
  std::string source;
  std::map<std::string, std::string> locations;
  /// The location of the first of `paths` that the scene writes, else the source.
  std::string location_of(std::initializer_list<const char*> paths) const;
};

} // namespace rubble
