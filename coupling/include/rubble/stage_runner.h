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
/// phi = asin((sigma_1 - sigma_2) / (sigma_1 + sigma_2)). Strains of a stage are measured on
/// the boundary polygon against its state at the start of that stage: axial strain
/// (H0 - H) / H0, volumetric (areal) strain (A0 - A) / A0.
///
/// Stress control is a proportional-integral servo on the boundary's strain rate:
///   e = (target - sigma) / target,  I <- I + e / kServoIntegralChecks  (each check),
///   rate = -max_rate * clamp(kServoGain * (e + I), -1, 1)   (1/s),
/// with max_rate kHydrostaticMaxRate (hydrostatic) or kLateralRateFactor times the axial
/// strain rate (the horizontal servo of biaxial shear).

#include "rubble/dem_engine.h"
#include "rubble/scene_def.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rubble
{

/// One row of the measured curves.
struct StageSample
{
  int stage = 0;                  ///< index into SceneDef::stages
  std::int64_t cycle = 0;         ///< DEM cycles since the run started
  double time = 0.0;              ///< s, simulated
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
};

/// The proportional servo's gain (1): a 10 % stress error drives the boundary at the full
/// rate. Reason: high enough that the stress settles within a few tenths of the tolerance,
/// low enough not to oscillate for the soft contacts of Table 2.
inline constexpr double kServoGain = 10.0;
/// Checks over which the servo's integral term acts (its integral time, in checks). Reason:
/// 20 checks of 50 cycles are several wave transits of a 1000-grain sample, slow enough
/// not to fight the proportional term, fast enough to remove the offset within 1 % strain.
inline constexpr double kServoIntegralChecks = 20.0;
/// The largest boundary strain rate of a hydrostatic stage, 1/s. Reason: keeps the inertial
/// number of the loading below 1e-3 at 0.5 MPa for the paper's 35-57 mm grains.
inline constexpr double kHydrostaticMaxRate = 0.2;
/// The horizontal servo of biaxial shear may strain up to this many times faster than the
/// axial strain rate. Reason: a dense assembly dilates, and its lateral strain rate then
/// exceeds the axial one (up to about 2x at the peak); a servo capped below that loses the
/// confining pressure.
inline constexpr double kLateralRateFactor = 5.0;
/// DEM cycles between two checks of a stage's target and two samples of the curves.
inline constexpr int kCheckInterval = 25;

class StageRunner
{
public:
  using Progress = std::function<void(const std::string& stage, double fraction)>;

  /// @pre the engine holds the particles and its boundary is set.
  StageRunner(DemEngine& engine, const SceneDef& scene);

  /// Runs stage `index` of the scene; appends its samples to `samples`.
  StageReport run(int index, std::vector<StageSample>& samples, const Progress& progress = {},
                  const std::function<void(const StageSample&)>& on_sample = {});

private:
  StageSample measure(int stage, const BoundaryState& start) const;

  DemEngine& engine_;
  const SceneDef& scene_;
  double mean_diameter_ = 0.0;
};

/// The shear results of a biaxial stage's samples.
struct ShearSummary
{
  double void_ratio_start = 0.0;        ///< 1, at the start of shear
  double peak_deviatoric = 0.0;         ///< Pa
  double axial_strain_at_peak = 0.0;    ///< 1
  double max_friction_angle = 0.0;      ///< rad
  double residual_deviatoric = 0.0;     ///< Pa, mean over the last 10 % of the axial strain
  double residual_friction_angle = 0.0; ///< rad, likewise
  double max_volumetric_strain = 0.0;   ///< 1, largest contraction
  double final_volumetric_strain = 0.0; ///< 1 (negative: dilation)
};

/// Summarizes the samples of stage `stage`. @pre the stage has samples.
ShearSummary summarize_shear(const std::vector<StageSample>& samples, int stage);

} // namespace rubble
