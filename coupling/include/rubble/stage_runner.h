#pragma once
/// @file
/// Runs the loading stages of a scene on any DemEngine (the paper's biaxial protocol, §4):
/// isotropic compaction under strain control, relaxation to a static state, hydrostatic
/// loading under stress control, and biaxial shear (vertical strain control at constant
/// horizontal stress). It talks to the engine only through the DemEngine interface.
///
/// Conventions (soil mechanics): stresses and strains are compression positive. sigma_1 is
/// the vertical average stress and sigma_2 the horizontal one (the paper's notation), the
/// deviatoric stress is q = sigma_1 - sigma_2, and the mobilized friction angle is
/// phi = asin((sigma_1 - sigma_2) / (sigma_1 + sigma_2)). Strains of a stage are those of the
/// boundary since the start of that stage: axial strain (H0 - H) / H0 from the boundary's
/// motion (H / H0 = exp(integral of L_yy dt), the imposed strain), volumetric (areal) strain
/// (A0 - A) / A0 from the area of the boundary polygon (the sample's own).
///
/// Stress control is a proportional-integral servo on the boundary's strain rate (extension
/// positive), checked every kCheckInterval cycles:
///   strain error  e = (target - sigma) / C,   C = 3 Z k_n / (4 pi (1 + e_void) t)
///                 (the assembly's affine stiffness from the coordination number Z),
///   response time T = kServoResponseTransits * sample size / sqrt(C (1 + e_void) / density),
///   integral      I <- clamp(I + e dt / (kServoIntegralResponses T^2), -max, max),
///   rate          = -clamp(e / T + I, -max_rate, max_rate)   (1/s),
/// with max_rate StageDef::max_strain_rate (hydrostatic) or kLateralRateFactor times the axial
/// strain rate (the horizontal servo of biaxial shear). Tying the servo to the time a wave
/// needs to cross the sample is what keeps it from oscillating: the boundary's stress answers
/// at once, the interior's only after a transit. The price is a lag: in biaxial shear the
/// lateral rate the sample needs arrives about one transit late, so sigma_2 strays from the
/// confining pressure by a share of C rate T / p (StageReport::transit_stress_ratio), which
/// grows with the sample's width at a given rate.

#include "rubble/coupler.h"
#include "rubble/dem_engine.h"
#include "rubble/scene_def.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rubble
{

class StateWriter;
class StateReader;

/// One row of the measured curves.
struct StageSample
{
  int stage = 0;                  ///< index into SceneDef::stages
  std::int64_t cycle = 0;         ///< DEM cycles since the run started
  double time = 0.0;              ///< s, simulated since the first stage began
  double axial_strain = 0.0;      ///< 1, of the stage
  double volumetric_strain = 0.0; ///< 1, of the stage
  double sigma_1 = 0.0;           ///< Pa, vertical
  double sigma_2 = 0.0;           ///< Pa, horizontal
  double deviatoric = 0.0;        ///< Pa, sigma_1 - sigma_2
  double friction_angle = 0.0;    ///< rad, mobilized
  double void_ratio = 0.0;        ///< 1
  double coordination = 0.0;      ///< 1
  double unbalanced = 0.0;        ///< 1, unbalanced force ratio
  double kinetic_energy = 0.0;    ///< J
  int n_particles = 0;            ///< free particles (grows as particles break)
  int n_cracked = 0;              ///< particles alive with a crack (breakage runs only)
  int n_broken = 0;               ///< breakage events so far in the run (breakage runs only)
  double mean_overlap = 0.0;      ///< m, DemDiagnostics::mean_overlap
};

/// One breakage round of a shear stage, as the driver saw it.
struct RoundLog
{
  double axial_strain = 0.0;          ///< 1, of the stage, when the round ran
  BreakageRound round;                ///< what the round did
  double kinetic_energy_before = 0.0; ///< J, at the sample before the round
  /// J, largest kinetic energy in the kKineticWatchChecks samples after the round: with
  /// kinetic_energy_before, the spike a breakage event sets off (children overlapping their
  /// neighbours would show here).
  double kinetic_energy_after_max = 0.0;
};

/// How a stage ended.
struct StageReport
{
  std::string name;
  StageType type = StageType::relax;
  std::int64_t cycles = 0; ///< DEM cycles of the stage
  bool reached = false;    ///< its target was reached (false: stopped at max_cycles)
  double void_ratio_end = 0.0;
  double sigma_1_end = 0.0, sigma_2_end = 0.0; ///< Pa
  /// Inertial number of the shear, I = rate * d_mean * sqrt(density / confining) (shear).
  double inertial_number = 0.0;
  /// A hydrostatic stage that ends on a constant area: the area's relative rate over its
  /// last window of kConstantAreaWindow inertial times, times d_mean sqrt(density / p) (1):
  /// how fast the sample still compacts when the next stage starts, in the form of the
  /// shear's inertial number (compare the two: the creep adds to the shear's early
  /// volumetric strain). 0 for the other stages, or if no window ended.
  double area_rate_inertial_number_end = 0.0;
  /// The stress that the shear's axial strain over one wave transit of the sample makes in
  /// the assembly, over the confining pressure, at the shear's start: C rate T / p, with C
  /// and T = max(width, height) / c the servo's stiffness and transit time (shear; 1). The
  /// lateral servo answers after one transit, so sigma_2 lags the rate the shear needs by
  /// an amount that grows with this ratio, not with the inertial number: a wider or stiffer
  /// sample needs a slower shear (Simulation warns above kMaxTransitStressRatio).
  double transit_stress_ratio = 0.0;
  int breakage_rounds = 0; ///< breakage rounds run in the stage
  /// DEM cycles between two rounds at the time step of the shear's start (0: none)
  std::int64_t breakage_interval = 0;
  double breakage_interval_seconds = 0.0; ///< s, simulated time between two rounds
  double breakage_seconds = 0.0;          ///< s, wall time of the rounds
  /// s, wall time of the stage, its rounds included (a stage resumed from a checkpoint: the
  /// time up to the checkpoint and the time since the resume). The DEM's share of it over
  /// cycles x particles is the stage's cost per particle-cycle.
  double wall_seconds = 0.0;
  std::vector<RoundLog> rounds; ///< every breakage round of the stage, in order
};

/// Relative slack on the simulated time between breakage rounds (1). Reason: time is summed
/// in steps of dt, so a round due after exactly k steps must not slip to k + 1 by rounding;
/// 1e-9 is far above the summation error and far below one step of any interval.
inline constexpr double kRoundTimeSlack = 1e-9;

/// The servo's response time in wave transits of the sample (1). Reason: the interior of the
/// sample follows the boundary after one transit; a servo faster than a few transits fights
/// the waves it sends and oscillates (measured: +-25 % on sigma_2 at 1194 grains with a
/// response of about one check).
inline constexpr double kServoResponseTransits = 1.0;
/// The shortest response time in check intervals (1). Reason: the servo sees the stress
/// averaged over the last interval, one interval late; with a response of one interval it
/// overshoots every check and settles into a period-2 limit cycle (measured: +-1 % on a
/// 120-grain sample that never became static), with two it is damped.
inline constexpr double kServoMinResponseChecks = 2.0;
/// The integral time in response times (1). Reason: the integral supplies the lateral rate
/// of a dilating sample, which changes as fast as the sample's state; measured on 120
/// grains, one response time keeps sigma_2 within 1.5 % outside slip events, two lag by 3-7 %.
inline constexpr double kServoIntegralResponses = 1.0;
/// The smallest coordination number the stiffness estimate uses (1). Reason: a loose sample
/// without contacts has no stiffness; the servo then moves at its rate limit anyway.
inline constexpr double kServoMinCoordination = 1.0;
/// The horizontal servo of biaxial shear may strain up to this many times faster than the
/// axial strain rate. Reason: a dense assembly dilates, and its lateral strain rate then
/// exceeds the axial one (up to about 2x at the peak); a servo capped below that loses the
/// confining pressure.
inline constexpr double kLateralRateFactor = 5.0;
/// The window over which a hydrostatic stage measures its area's rate, in inertial times
/// d sqrt(rho / p) (1). Reason: a dense assembly at constant pressure creeps by slip events
/// of about one inertial time each (measured on the BD 2 MPa sample: the area's rate over
/// 6 inertial times moves between 1.6e-5 and 1.3e-4 in inertial-number form); ten of them
/// average several events, and at 2 MPa they are about 7,500 cycles, 2.5 % of the stage.
inline constexpr double kConstantAreaWindow = 10.0;
/// DEM cycles between two checks of a stage's target and two samples of the curves.
inline constexpr int kCheckInterval = 25;
/// Samples after a breakage round over which its kinetic-energy spike is watched (1).
/// Reason: 4 x kCheckInterval = 100 cycles, several contact periods (a contact's period is
/// 2 pi / time_step_safety ~ 30 cycles at the default safety), long enough for an overlap
/// released by a split to turn into motion, and short enough not to mix in the next round.
inline constexpr int kKineticWatchChecks = 4;

class StageRunner
{
public:
  using Progress = std::function<void(const std::string& stage, double fraction)>;

  /// @pre the engine holds the particles and its boundary is set.
  StageRunner(DemEngine& engine, const SceneDef& scene);

  /// Breakage: during biaxial shear, a breakage round every interval_percent of the stage's
  /// expected duration, -ln(1 - max strain) / rate (held in simulated time, so the rounds
  /// stay evenly spaced in strain when the time step shrinks). Without a coupler, none.
  void set_coupler(Coupler* coupler) { coupler_ = coupler; }

  /// Runs stage `index` of the scene; appends its samples to `samples`. `at_check`, if
  /// given, is called after every check that did not end the stage: the place where
  /// save_state() can write the stage in progress.
  StageReport run(int index, std::vector<StageSample>& samples, const Progress& progress = {},
                  const std::function<void(const StageSample&)>& on_sample = {},
                  const std::function<void()>& at_check = {});

  /// @name Checkpoints (state_io.h)
  /// save_state(): the runner's state, with the stage in progress if called from run()'s
  /// `at_check` (the servos, the strains so far, the last sample, the breakage clock).
  /// restore_state() reads it into a runner made for the restored engine; resume() then
  /// continues that stage, with the same samples, rounds and report as an uninterrupted
  /// run() (the samples before the checkpoint are the caller's). Without a stage in
  /// progress in the state, resume() throws rubble::Error.
  /// @{
  void save_state(StateWriter& out) const;
  void restore_state(StateReader& in);
  StageReport resume(std::vector<StageSample>& samples, const Progress& progress = {},
                     const std::function<void(const StageSample&)>& on_sample = {},
                     const std::function<void()>& at_check = {});
  /// @}

private:
  /// The sample now; `boundary` receives the boundary state it was measured on.
  /// @param area0 m^2, the boundary's area at the start of the stage
  StageSample measure(int stage, const Vec2& log_stretch, double area0,
                      BoundaryState& boundary) const;

  /// A proportional-integral servo on one stress (stage_runner.cc).
  struct Servo
  {
    double target = 0.0, max_rate = 0.0; ///< Pa, 1/s
    double integral = 0.0;               ///< 1/s
    double rate(double sigma, double stiffness, double response, double dt);
  };
  /// What run() carries from one check to the next.
  struct Loop
  {
    int index = 0;
    StageReport report;
    std::int64_t first = 0; ///< DEM cycles when the stage began
    double e0 = 0.0;
    bool own_friction = false;
    Vec2 log_stretch{0.0, 0.0};
    double area0 = 0.0; ///< m^2, the boundary's area when the stage began
    BoundaryState boundary;
    StageSample x;
    Servo servo_x, servo_y;
    double dt_check = 0.0;
    bool breakage = false;
    double since_round = 0.0;
    int watch = 0;
    /// Hydrostatic: the simulated time (s) and volumetric strain at the start of the area
    /// rate's window; a negative time: the stress has not yet been within tolerance.
    double area_window_time = -1.0;
    double area_window_strain = 0.0;
  };
  StageReport loop(Loop& l, std::vector<StageSample>& samples, const Progress& progress,
                   const std::function<void(const StageSample&)>& on_sample,
                   const std::function<void()>& at_check);
  /// Calls io(field) for every field of a Loop, in one order (save_state, restore_state).
  template <class Io, class L>
  static void loop_fields(Io&& io, L& loop);
  const Loop* current_ = nullptr; ///< the stage in progress (during run() and resume())
  std::optional<Loop> restored_;  ///< read by restore_state(), for resume()

  DemEngine& engine_;
  const SceneDef& scene_;
  Coupler* coupler_ = nullptr;
  double mean_diameter_ = 0.0;
  int n_fixed_ = 0;   ///< fixed particles (walls), counted once
  double time_ = 0.0; ///< s, simulated time of all stages run so far
};

/// The shear results of a biaxial stage's samples. The peak measures (peak, strain at peak,
/// largest angle, largest contraction) are taken on the curves averaged over 0.5 % of axial
/// strain around each sample, not on single samples, whose boundary stresses fluctuate.
struct ShearSummary
{
  double void_ratio_start = 0.0;        ///< 1, at the start of shear
  double peak_deviatoric = 0.0;         ///< Pa, of the averaged sigma_1 - sigma_2
  double axial_strain_at_peak = 0.0;    ///< 1
  double max_friction_angle = 0.0;      ///< rad, asin(q / (sigma_1 + sigma_2)) of the averages
  double max_stress_ratio = 0.0;        ///< 1, largest sigma_1 / sigma_2 of the averages
  double residual_deviatoric = 0.0;     ///< Pa, mean over the last 10 % of the axial strain
  double residual_friction_angle = 0.0; ///< rad, likewise
  double max_volumetric_strain = 0.0;   ///< 1, largest contraction of the averaged curve
  double final_volumetric_strain = 0.0; ///< 1 (negative: dilation)
};

/// Summarizes the samples of stage `stage`. @pre the stage has samples.
ShearSummary summarize_shear(const std::vector<StageSample>& samples, int stage);

} // namespace rubble
