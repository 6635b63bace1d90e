#pragma once
/// @file
/// A run of one scene: builds only what the scene declares, runs its stages, and reports.
///
/// Lifecycle:
///  1. Simulation(scene, registry): nothing is built yet;
///  2. check(): every backend the scene needs is available (throws rubble::Error otherwise);
///  3. run(progress): for a specimen scene ([specimen]), builds the crack solver and runs the
///     specimen (specimen.h), nothing else; otherwise builds the particles, then (if the scene has
///     stages) the DEM engine, (if breakage is declared) the crack solver, and runs the stages;
///     or the same stage by stage: start(), run_stage() until stages_done(), finish();
///  4. the RunReport holds everything the writers in adapters/ need.

#include "rubble/backend_registry.h"
#include "rubble/breakage_measures.h"
#include "rubble/particle_set.h"
#include "rubble/scene_def.h"
#include "rubble/specimen.h"
#include "rubble/stage_runner.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace rubble
{

class StateWriter;
class StateReader;

/// What a run reports while it runs, to its progress callback (a progress line, a log).
struct RunProgress
{
  /// "generating particles", the loading stage's name, or "specimen".
  std::string stage;
  int stage_number = 0;  ///< k of "stage k/N", from 1; 0 while the particles are generated
  int n_stages = 0;      ///< N: the scene's loading stages (1 for a specimen scene)
  double fraction = 0.0; ///< [0, 1], of the current stage, as its own criterion measures it
  /// The latest sample of a loading stage (cycles, e, q, unbalanced force, broken and cracked
  /// counts); null outside loading stages. Valid during the call only.
  const StageSample* sample = nullptr;
  double time_step = 0.0; ///< s, the DEM's time step now (0 outside loading stages)
  /// DEM cycles since the run started when the current loading stage began (also for a
  /// stage resumed from a checkpoint, which began before this process did).
  std::int64_t stage_first_cycle = 0;
};

/// Progress of a run, called often (every check of a stage): keep it cheap.
using ProgressFn = std::function<void(const RunProgress&)>;

/// One contact of a force-network snapshot: the branch between two particle centres.
struct NetworkEdge
{
  Vec2 a{0.0, 0.0}, b{0.0, 0.0}; ///< m, the two centres
  double normal_force = 0.0;     ///< N, magnitude of the contact force
};

/// What becomes of a particle of a snapshot, seen from the end of the run.
enum class ParticleFate : int
{
  intact = 0,          ///< a generated grain that stays whole to the end of the run
  breaks = 1,          ///< a generated grain that breaks after this snapshot
  fragment = 2,        ///< a piece of a broken grain, whole to the end of the run
  fragment_breaks = 3, ///< a piece of a broken grain that breaks again after this snapshot
};

/// The state of a biaxial shear at one axial strain: particles and contact-force network.
struct NetworkSnapshot
{
  int stage = 0;
  double axial_strain = 0.0; ///< 1
  double time = 0.0;         ///< s, simulated since the first stage began
  std::vector<NetworkEdge> edges;
  std::vector<ConvexPolygon> shapes; ///< m, world coordinates, free particles
  std::vector<ParticleId> ids;       ///< per shape
  std::vector<Vec2> velocity;        ///< m/s
  std::vector<double> angle;         ///< rad
  std::vector<ParticleFate> fate;    ///< per shape, set when the run has ended
  /// Per shape: the crack path (m, world coordinates) of a particle with a crack that has
  /// not (yet) split it; empty for the others. Breakage runs only.
  std::vector<std::vector<Vec2>> cracks;
};

struct RunReport
{
  ParticleSet particles; ///< as generated (before any stage)
  /// After the stages: the particles' shapes (world, m) and materials; empty without stages.
  std::vector<ConvexPolygon> final_shapes;
  std::vector<int> final_material;
  std::vector<char> final_fragment; ///< per final shape: 1 if it is a piece of a broken grain
  std::vector<StageSample> samples; ///< measured every kCheckInterval cycles
  std::vector<StageReport> stages;
  std::vector<NetworkSnapshot> networks; ///< at OutputDef::force_network_strains
  /// Biaxial shear: the stress in the sub-circles (OutputDef::sub_circle_radii) with every
  /// sample, and the particles' centroids every OutputDef::trajectory_strain_step and at the
  /// end of the stage.
  std::vector<SubCircleSample> sub_circles;
  std::vector<TrajectoryFrame> trajectory_frames;
  std::int64_t dem_cycles = 0;
  double time_step = 0.0;    ///< s
  double solid_area = 0.0;   ///< m^2, sum of particle areas
  double wall_seconds = 0.0; ///< s, for the whole run
  bool dem_built = false;    ///< a DEM engine was built (the scene has stages)
  bool crack_solver_built = false;
  /// Breakage ([effects.breakage] only): rounds, events, and the cracked particles at the end.
  BreakageTotals breakage;
  int n_cracked = 0;
  /// What the DEM engine did instead of something declared (DemEngine::substitutions()).
  std::vector<std::string> dem_substitutions;
  /// What the run did not do as the scene asked (a stage stopped at its cycle cap short of
  /// its target, a shear above the quasi-static inertial number or above kMaxTransitStressRatio,
  /// a shear started on a creep above kMaxCreepShare of its rate), one sentence each.
  std::vector<std::string> warnings;
  /// A specimen scene ([specimen]): its run; nothing else is built.
  std::optional<SpecimenReport> specimen;
};

class Simulation
{
public:
  /// @param threads worker threads of the breakage rounds; 0: all hardware threads. The
  ///        results do not depend on it (the coupler orders its events by particle id).
  Simulation(SceneDef scene, const BackendRegistry& registry, int threads = 0);

  /// Everything run() would refuse, refused before any work, located at the scene key at
  /// fault (SceneDef::locations): a backend that is not available; a specimen whose polygon
  /// degenerates, or probes or a flaw outside it; particles that cannot be placed (they are
  /// generated here, once, and run() uses them); a biaxial shear whose inertial number
  /// would pass kMaxInertialNumber. Throws rubble::Error.
  void check() const;
  RunReport run(const ProgressFn& progress = {});

  /// @name Stage by stage
  /// run() is start(), run_stage() until stages_done(), then finish(); a script can do the
  /// same and look at the assembly between the stages (YADE's PyRunner habit). The report is
  /// the same, bit for bit, as run()'s (wall time aside, which runs from start() to
  /// finish()). Not for a specimen scene (no stages): start() throws rubble::Error, as do
  /// calls out of this order and any call after a stage was interrupted by an exception
  /// (its state is then half a stage).
  /// @{
  void start(const ProgressFn& progress = {});
  /// Runs the next stage; returns its report (valid until finish()).
  const StageReport& run_stage(const ProgressFn& progress = {});
  bool stages_done() const;       ///< true before start() too
  std::size_t next_stage() const; ///< index into SceneDef::stages of the stage run_stage() runs
  /// The DEM engine between stages (the assembly's state); null before start() or for a scene
  /// without stages.
  const DemEngine* engine() const;
  /// What has been reported so far (samples, stage reports); null before start().
  const RunReport* report_so_far() const;
  RunReport finish();
  /// @}

  /// @name Checkpoints (state_io.h)
  /// `hook` is called after every check of a loading stage (every kCheckInterval DEM cycles)
  /// that did not end it; from inside it, write_state() writes the whole run so far: the
  /// report, the DEM engine, the coupler's cracks and the stage in progress (not the crack
  /// solver's cached models, which are rebuilt, nor the generated particles, which check()
  /// makes again from the scene). start_from() is start() for a run from such a state, made
  /// with the same scene; run_stage() then resumes the stage, and the report from finish()
  /// is the uninterrupted run's (wall times and the crack cache's counts aside).
  /// @{
  void set_check_hook(std::function<void(const RunProgress&)> hook)
  {
    check_hook_ = std::move(hook);
  }
  void write_state(StateWriter& out) const;
  void start_from(StateReader& in, const ProgressFn& progress = {});
  /// @}

  Simulation(Simulation&&) noexcept;
  ~Simulation();

  const SceneDef& scene() const noexcept { return scene_; }

private:
  bool needs_dem() const { return !scene_.stages.empty(); }
  bool needs_crack_solver() const
  {
    return scene_.effects.breakage.has_value() || scene_.specimen.has_value();
  }

  SceneDef scene_;
  const BackendRegistry& registry_;
  int threads_ = 0;
  mutable std::optional<ParticleSet> particles_; ///< generated by check()
  struct Running;
  Running& running(const char* what);
  std::unique_ptr<Running> running_; ///< between start() and finish()
  std::function<void(const RunProgress&)> check_hook_;
  /// start() and start_from(): `in` null builds the run from the scene.
  void begin(StateReader* in, const ProgressFn& progress);
};

/// The largest inertial number check() accepts for a biaxial shear, I = rate d_mean
/// sqrt(density / confining pressure) (1). Reason: beyond 0.1 granular flow is no longer
/// dense but collisional (GDR MiDi 2004); the grains then fly apart (measured: a 1e6 /s shear
/// blows the assembly up until the contact search exhausts the memory).
inline constexpr double kMaxInertialNumber = 0.1;
/// The quasi-static limit of the inertial number (1). Reason: below 1e-3 the stress-strain
/// response of a granular assembly does not depend on the rate (GDR MiDi 2004; da Cruz et
/// al. 2005); a shear above it is reported as a warning.
inline constexpr double kQuasiStaticInertialNumber = 1e-3;

/// The largest transit stress ratio (StageReport::transit_stress_ratio, C rate T / p) at which
/// a biaxial shear holds its confining pressure about as the paper's 1194-grain sample does
/// at its 0.25 /s (1); a shear above it is reported as a warning. Reason: the lateral servo
/// answers after one wave transit, so sigma_2 overshoots in proportion to the stress of one
/// transit's strain (measured at 2 MPa in the first 0.62 % of shear: +12 % at 1194 grains
/// and 0.25 /s, ratio 0.94; +25 % at 5000 grains and 0.25 /s; +12 % at 5000 grains and
/// 0.122 /s; +50 % at 20,000 grains and 0.25 /s; the quick start's soft 250 grains, 0.05:
/// +3 %, its noise); 1.2 allows about +15 %, and leaves the paper's sample a margin for
/// other seeds.
inline constexpr double kMaxTransitStressRatio = 1.2;

/// The creep a hydrostatic stage leaves the biaxial shear that follows it, as a share of the
/// shear's rate (StageReport::area_rate_inertial_number_end over the shear's
/// inertial_number; 1), that the shipped scenes keep: their 5e-5 against I = 4e-4. A share
/// above kMaxCreepShare is reported as a warning, with the end criterion that brings it back
/// to kSettledCreepShare. Reason: the paper's 1194-grain sample ends within 0.125 (measured
/// 0.10 over the stage's last 10 inertial times); twice that lets a wider sample go while it
/// still compacts at an almost steady rate (measured at 20,000 grains and the scene's 5e-5:
/// 0.48 of its shear's rate, e 0.316 -> 0.302 over the stage's last fifth). 0.125 is the
/// shipped scenes' share, not a settled state: at 1194 grains two of three seeds still creep
/// there (e 0.008-0.009 above where they settle, near 1.25e-5), and at 20,000 grains the
/// criterion it suggests (1.22e-5) is not reached in the default 1,000,000 cycles
/// (docs/studies/hydrostatic_end, section 3; docs/studies/scaling, seventeenth session).
inline constexpr double kSettledCreepShare = 0.125;
inline constexpr double kMaxCreepShare = 2.0 * kSettledCreepShare;

/// The inertial number of a biaxial shear of `stage` for grains of mean equivalent diameter
/// `mean_diameter` (m) of the scene's first material (as StageRunner measures it).
double inertial_number(const SceneDef& scene, const StageDef& stage, double mean_diameter);

} // namespace rubble
