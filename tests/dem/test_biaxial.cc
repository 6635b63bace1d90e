// A reduced biaxial test, run as a user runs it (scene file -> Simulation), checking the
// stress path of the paper's protocol: the servo holds sigma_2 at the confining pressure
// while sigma_1 rises to a peak.
#include "rubble/dem/register.h"
#include "rubble/error.h"
#include "rubble/io/scene_reader.h"
#include "rubble/simulation.h"
#include "rubble/stage_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>
#include <iomanip>
#include <sstream>

using namespace rubble;

namespace
{
constexpr double kDeg = 180.0 / 3.14159265358979323846;

/// Runs the scene file at `path` (relative to the source tree) as a user runs it.
RunReport run_scene(const std::string& path, const std::vector<std::string>& overrides = {},
                    int threads = 0)
{
  const std::string file = std::string(std::getenv("RUBBLE_SOURCE_DIR")) + "/" + path;
  const SceneDef scene = io::read_scene_file(file, overrides);
  BackendRegistry registry;
  dem::register_engines(registry);
  return Simulation(scene, registry, threads).run();
}

RunReport run_reduced_biaxial(const std::vector<std::string>& overrides = {})
{
  return run_scene("tests/data/reduced_biaxial.toml", overrides);
}

/// The run's first warning that contains `text` (r.warnings.end() if none).
std::vector<std::string>::const_iterator warning_with(const RunReport& r, const std::string& text)
{
  return std::find_if(r.warnings.begin(), r.warnings.end(),
                      [&](const std::string& w) { return w.find(text) != std::string::npos; });
}

/// The number a warning suggests after `key` ("... key = 1.23e-05 ..."); NaN if it has none.
double suggested_value(const std::string& warning, const std::string& key)
{
  const std::size_t at = warning.find(key + " = ");
  return at == std::string::npos ? std::nan("") : std::stod(warning.substr(at + key.size() + 3));
}
} // namespace

TEST(ReducedBiaxial, ConfiningPressureHeldWhileSigma1RisesToAPeak)
{
  const RunReport r = run_reduced_biaxial();
  ASSERT_EQ(r.stages.size(), 4u);
  for (const StageReport& s : r.stages)
    EXPECT_TRUE(s.reached) << s.name << " stopped at max_cycles";
  const int shear = 3;
  const double p = 1e6;
  std::vector<StageSample> s;
  for (const StageSample& x : r.samples)
    if (x.stage == shear)
      s.push_back(x);
  ASSERT_GT(s.size(), 50u);

  // sigma_2 within 2 % of the confining pressure while sigma_1 rises to its peak, as a running
  // mean over 250 cycles: single snapshots of a 120-grain sample fluctuate by several %.
  // After the peak a sample this small fails in slip events that drop sigma_1 by 10-20 %
  // within a millisecond, faster than a servo on the boundary can follow (measured: sigma_2
  // down by 5 % for 250 cycles); there the bound is kPostPeakTolerance. Over the whole
  // shear the servo leaves no bias: the mean is within kBiasTolerance.
  constexpr double kConfiningTolerance = 0.02;
  constexpr double kPostPeakTolerance = 0.08;
  constexpr double kBiasTolerance = 0.01;
  constexpr std::size_t kWindow = 250 / kCheckInterval;
  const ShearSummary sum = summarize_shear(r.samples, shear);
  double overall = 0.0;
  for (const StageSample& x : s)
    overall += x.sigma_2 / static_cast<double>(s.size());
  EXPECT_NEAR(overall / p, 1.0, kBiasTolerance);
  for (std::size_t i = 0; i + kWindow <= s.size(); ++i)
  {
    double mean = 0.0;
    for (std::size_t k = i; k < i + kWindow; ++k)
      mean += s[k].sigma_2 / kWindow;
    const bool before_peak = s[i + kWindow - 1].axial_strain <= sum.axial_strain_at_peak;
    EXPECT_NEAR(mean / p, 1.0, before_peak ? kConfiningTolerance : kPostPeakTolerance)
        << "at axial strain " << s[i].axial_strain << (before_peak ? " (before" : " (after")
        << " the peak at " << sum.axial_strain_at_peak << ")";
  }

  // sigma_1 rises to a peak: from sigma_2 at the start to a mobilized friction angle of
  // frictional angular grains (mu = 0.5, Table 2). The bounds are wide on purpose: a sample
  // this small has no sharp peak (its curve plateaus with fluctuations of a few degrees),
  // and its boundary layer is a large part of it (measured: 30 degrees in the ring, 33
  // between servo walls; 25-26 for 1194 grains at 12 %). Without friction the angular grains still
  // interlock and it gives 19: the lower bound lies between, so that lost friction fails the test.
  EXPECT_NEAR(s.front().deviatoric / p, 0.0, 0.05);
  EXPECT_GT(sum.max_friction_angle * kDeg, 24.0);
  EXPECT_LT(sum.max_friction_angle * kDeg, 45.0);
  EXPECT_GT(sum.peak_deviatoric, 0.4 * p);
  // Contraction first (the paper's Fig. 19).
  EXPECT_GT(sum.max_volumetric_strain, 0.0);
  // Quasi-static: the inertial number of the shear is reported and small.
  EXPECT_GT(r.stages[shear].inertial_number, 0.0);
  EXPECT_LT(r.stages[shear].inertial_number, 2e-3);
}

TEST(ReducedBiaxial, TheHydrostaticStageEndsWhenItsAreaIsConstant)
{
  // The paper's protocol (§4): stress-controlled hydrostatic loading until the area is
  // constant. Checked from the curves alone: at the end the stress is within tolerance, and
  // the area's rate over the window before the end, in inertial-number form, is below the
  // stage's area_rate_inertial_number; the window began after the stress first came within
  // tolerance; the stage reports that rate (area_rate_inertial_number_end). With
  // area_rate_inertial_number = 0 the stage ends on a static state instead.
  const int hydro = 2;
  const double p = 1e6, rho = 2500.0; // Pa, kg/m^3 (the scene's and the default material's)
  const auto check = [&](const RunReport& r, double area_rate)
  {
    ASSERT_TRUE(r.stages[hydro].reached);
    std::vector<StageSample> s;
    for (const StageSample& x : r.samples)
      if (x.stage == hydro)
        s.push_back(x);
    ASSERT_GT(s.size(), 2u);
    const StageDef def;
    const auto within = [&](const StageSample& x) {
      return std::max(std::abs(x.sigma_1 - p), std::abs(x.sigma_2 - p)) < def.stress_tolerance * p;
    };
    const StageSample& end = s.back();
    EXPECT_TRUE(within(end));
    if (area_rate <= 0.0)
    {
      EXPECT_LT(end.unbalanced, def.unbalanced_force_ratio);
      EXPECT_EQ(r.stages[hydro].area_rate_inertial_number_end, 0.0); // no window measured
      return;
    }
    double d = 0.0; // no breakage: the final shapes are the grains of the stage
    for (const ConvexPolygon& g : r.final_shapes)
      d += g.equivalent_diameter() / static_cast<double>(r.final_shapes.size());
    const double inertial_time = d * std::sqrt(rho / p);
    const double window = kConstantAreaWindow * inertial_time;
    const auto first = std::find_if(s.begin(), s.end(), within);
    ASSERT_NE(first, s.end());
    EXPECT_GE(end.time - first->time, window * (1.0 - 1e-9));
    // The window's start: the last sample at least one window before the end.
    auto start = s.begin();
    for (auto it = s.begin(); it != s.end(); ++it)
      if (end.time - it->time >= window * (1.0 - 1e-9))
        start = it;
    EXPECT_GE(start->time, first->time);
    const double rate = std::log((1.0 - end.volumetric_strain) / (1.0 - start->volumetric_strain)) /
                        (end.time - start->time);
    EXPECT_LT(std::abs(rate) * inertial_time, area_rate);
    // Reason: the runner's mean diameter is summed in another order than this one's.
    constexpr double kSummationOrder = 1e-9;
    EXPECT_NEAR(r.stages[hydro].area_rate_inertial_number_end, std::abs(rate) * inertial_time,
                kSummationOrder * std::abs(rate) * inertial_time);
  };
  const std::vector<std::string> hydrostatic_only = {"stage[3].max_axial_strain_percent=0.01"};
  const RunReport standard = run_reduced_biaxial(hydrostatic_only);
  check(standard, StageDef{}.area_rate_inertial_number);
  // A stricter constant area takes no less time (the knob is read).
  std::vector<std::string> strict = hydrostatic_only;
  strict.push_back("stage[2].area_rate_inertial_number=1e-5");
  const RunReport longer = run_reduced_biaxial(strict);
  check(longer, 1e-5);
  EXPECT_GE(longer.stages[hydro].cycles, standard.stages[hydro].cycles);
  std::vector<std::string> still = hydrostatic_only;
  still.push_back("stage[2].area_rate_inertial_number=0");
  check(run_reduced_biaxial(still), 0.0);
}

TEST(ReducedBiaxial, TheHydrostaticServoKeepsItsStrainRateCap)
{
  // max_strain_rate_per_s caps the servo's boundary strain rate per direction. The axial
  // strain is the imposed one, (H0 - H) / H0 = 1 - exp(integral of L_yy dt), so between two
  // samples |d ln(1 - axial)| <= cap dt exactly (up to rounding). The loading from the relaxed
  // state runs at the cap (the check is not vacuous), and a lower cap takes more cycles.
  const int hydro = 2;
  const auto fastest = [&](const RunReport& r)
  {
    double fastest = 0.0;
    const StageSample* prev = nullptr;
    for (const StageSample& x : r.samples)
    {
      if (x.stage != hydro)
        continue;
      if (prev && x.time > prev->time)
        fastest = std::max(fastest,
                           std::abs(std::log1p(-x.axial_strain) - std::log1p(-prev->axial_strain)) /
                               (x.time - prev->time));
      prev = &x;
    }
    return fastest;
  };
  const double cap = 0.05;                    // 1/s, a quarter of the default
  constexpr double kRoundingTolerance = 1e-9; // relative: sums of cap dt over a window
  const std::vector<std::string> hydrostatic_only = {"stage[3].max_axial_strain_percent=0.01"};
  std::vector<std::string> slow = hydrostatic_only;
  slow.push_back("stage[2].max_strain_rate_per_s=" + std::to_string(cap));
  const RunReport capped = run_reduced_biaxial(slow);
  const RunReport standard = run_reduced_biaxial(hydrostatic_only);
  ASSERT_TRUE(capped.stages[hydro].reached);
  EXPECT_LE(fastest(capped), cap * (1.0 + kRoundingTolerance));
  EXPECT_GT(fastest(capped), 0.9 * cap);
  EXPECT_GT(fastest(standard), 2.0 * cap);
  EXPECT_GT(capped.stages[hydro].cycles, standard.stages[hydro].cycles);
}

TEST(ReducedBiaxial, StageByStageGivesTheReportOfOneRun)
{
  // A script may run the stages one by one and read the assembly in between; what it gets at
  // the end must be run()'s report, bit for bit (the same engine, stepped the same way).
  const std::string file =
      std::string(std::getenv("RUBBLE_SOURCE_DIR")) + "/tests/data/reduced_biaxial.toml";
  const SceneDef scene =
      io::read_scene_file(file, {"particles.count=40", "stage[3].max_axial_strain_percent=0.5",
                                 "stage[2].max_cycles=20000"});
  BackendRegistry registry;
  dem::register_engines(registry);
  const RunReport whole = Simulation(scene, registry).run();
  ASSERT_GT(std::count_if(whole.samples.begin(), whole.samples.end(),
                          [](const StageSample& x) { return x.stage == 3; }),
            10)
      << "the comparison needs a shear that runs";

  Simulation sim(scene, registry);
  EXPECT_TRUE(sim.stages_done()) << "nothing to run before start()";
  EXPECT_THROW(sim.run_stage(), Error);
  sim.start();
  EXPECT_THROW(sim.start(), Error);
  EXPECT_THROW(sim.finish(), Error) << "stages remain";
  while (!sim.stages_done())
  {
    const std::size_t k = sim.next_stage();
    const StageReport& done = sim.run_stage();
    EXPECT_EQ(done.name, scene.stages[k].name);
    ASSERT_NE(sim.engine(), nullptr);
    const StageSample& last = sim.report_so_far()->samples.back();
    EXPECT_EQ(last.stage, static_cast<int>(k));
    EXPECT_EQ(static_cast<int>(sim.engine()->n_particles()), last.n_particles);
  }
  EXPECT_THROW(sim.run_stage(), Error) << "all stages have run";
  const RunReport stepped = sim.finish();
  EXPECT_THROW(sim.finish(), Error);

  ASSERT_EQ(stepped.samples.size(), whole.samples.size());
  for (std::size_t k = 0; k < whole.samples.size(); ++k)
  {
    ASSERT_EQ(stepped.samples[k].cycle, whole.samples[k].cycle) << "sample " << k;
    ASSERT_EQ(stepped.samples[k].sigma_1, whole.samples[k].sigma_1) << "sample " << k;
    ASSERT_EQ(stepped.samples[k].void_ratio, whole.samples[k].void_ratio) << "sample " << k;
  }
  ASSERT_EQ(stepped.final_shapes.size(), whole.final_shapes.size());
  for (std::size_t k = 0; k < whole.final_shapes.size(); ++k)
    ASSERT_EQ(stepped.final_shapes[k].vertices(), whole.final_shapes[k].vertices()) << k;
  EXPECT_EQ(stepped.dem_cycles, whole.dem_cycles);
}

TEST(ReducedBiaxial, AShearStartedOnACreepAboveItsShareOfTheRateIsReported)
{
  // A hydrostatic stage let go at a loose end criterion leaves the shear a sample that still
  // compacts: reported when the creep it ended on is above kMaxCreepShare of the shear's
  // inertial number, with the criterion that brings it to kSettledCreepShare; ended at that
  // criterion, the stage leaves no warning (its last window is below the criterion).
  const int hydro = 2, shear = 3;
  const auto run = [](double end)
  {
    std::ostringstream value;
    value << std::setprecision(17) << end;
    // A tenth of the scene's shear rate: the creep a loose end leaves is then a large share.
    return run_reduced_biaxial({"stage[2].area_rate_inertial_number=" + value.str(),
                                "stage[3].axial_strain_rate_per_s=0.01",
                                "stage[3].max_axial_strain_percent=0.05"});
  };
  const auto creep_warning = [](const RunReport& r) { return warning_with(r, "still compacted"); };
  const auto share = [&](const RunReport& r)
  { return r.stages[hydro].area_rate_inertial_number_end / r.stages[shear].inertial_number; };
  // The loosest end the reader accepts: the stage ends at its first window within tolerance.
  const RunReport loose = run(1.0);
  ASSERT_TRUE(loose.stages[hydro].reached);
  ASSERT_GT(share(loose), kMaxCreepShare) << "the test needs a creep above the share";
  const auto w = creep_warning(loose);
  ASSERT_NE(w, loose.warnings.end());
  const double suggested = suggested_value(*w, "area_rate_inertial_number");
  ASSERT_TRUE(std::isfinite(suggested)) << *w;
  // Reason: the message prints the criterion to 3 significant digits.
  constexpr double kPrinted = 5e-3;
  EXPECT_NEAR(suggested, kSettledCreepShare * loose.stages[shear].inertial_number,
              kPrinted * suggested);
  const RunReport settled = run(suggested);
  ASSERT_TRUE(settled.stages[hydro].reached);
  EXPECT_LE(share(settled), kMaxCreepShare);
  EXPECT_EQ(creep_warning(settled), settled.warnings.end());
  EXPECT_GE(settled.stages[hydro].cycles, loose.stages[hydro].cycles);
}

TEST(ReducedBiaxial, TheShearsTransitStressGrowsAsItsRateAndTheSamplesWidth)
{
  // The lateral servo answers after one wave transit of the sample, so what sets its lag is
  // the stress that the shear's strain over one transit makes in the assembly, C rate T / p
  // (T = width / wave speed). It is measured at the shear's start, which the shear's rate
  // does not change: 60 times the rate gives 60 times the ratio, to round-off. Four times
  // the grains at the same void ratio make the sample twice as wide (the stiffness and
  // wave speed moving with the coordination and void ratio reached, which differ between the
  // two samples by up to kStateTolerance). A shear above kMaxTransitStressRatio is reported,
  // with the rate that would bring it to the limit; at that rate the warning goes away.
  constexpr double kRoundingTolerance = 1e-12; // products of the same numbers
  constexpr double kStateTolerance = 0.25;     // measured: +4 to +14 % on seeds 1-5
  constexpr double kFast = 60.0;               // times the scene's rate: above the limit
  const double rate = 0.1;                     // 1/s, the scene's
  const auto run = [](int count, double r)
  {
    return run_reduced_biaxial({"particles.count=" + std::to_string(count),
                                "stage[3].axial_strain_rate_per_s=" + std::to_string(r),
                                "stage[3].max_axial_strain_percent=0.3"});
  };
  const auto transit_warning = [](const RunReport& r) { return warning_with(r, "wave transit"); };
  const int shear = 3;
  const RunReport slow = run(120, rate), fast = run(120, kFast * rate), wide = run(480, rate);
  const double r_slow = slow.stages[shear].transit_stress_ratio;
  ASSERT_GT(r_slow, 0.0);
  EXPECT_NEAR(fast.stages[shear].transit_stress_ratio / r_slow, kFast, kFast * kRoundingTolerance);
  EXPECT_NEAR(wide.stages[shear].transit_stress_ratio / r_slow, 2.0, 2.0 * kStateTolerance);
  for (int k = 0; k < shear; ++k)
    EXPECT_EQ(slow.stages[k].transit_stress_ratio, 0.0) << "only a shear has one";
  EXPECT_EQ(transit_warning(slow), slow.warnings.end());

  ASSERT_GT(fast.stages[shear].transit_stress_ratio, kMaxTransitStressRatio)
      << "the test needs a shear above the limit";
  const auto w = transit_warning(fast);
  ASSERT_NE(w, fast.warnings.end());
  const double suggested = suggested_value(*w, "axial_strain_rate_per_s");
  ASSERT_TRUE(std::isfinite(suggested)) << *w;
  EXPECT_NEAR(suggested,
              kFast * rate * kMaxTransitStressRatio / fast.stages[shear].transit_stress_ratio,
              1e-2 * suggested); // printed to 3 digits
  const RunReport at_limit = run(120, 0.99 * suggested);
  EXPECT_LT(at_limit.stages[shear].transit_stress_ratio, kMaxTransitStressRatio);
  EXPECT_EQ(transit_warning(at_limit), at_limit.warnings.end());
}

namespace
{
/// The shear of examples/biaxial/bd_0.5mpa.toml (the examples' contact stiffness, ring and
/// damping) on `count` grains, to 12 %, with the given extra overrides.
struct ExampleShear
{
  RunReport report;
  ShearSummary shear;
};
ExampleShear shear_bd_example(int count, const std::vector<std::string>& extra = {})
{
  std::vector<std::string> overrides = {"particles.count=" + std::to_string(count),
                                        "stage[3].max_axial_strain_percent=12",
                                        "output.plots=false"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  ExampleShear r{run_scene("examples/biaxial/bd_0.5mpa.toml", overrides, 1), {}};
  r.shear = summarize_shear(r.report.samples, 3);
  return r;
}
} // namespace

TEST(ReducedBiaxial, AtTheExamplesSettingsItContractsThenDilatesAndFrictionAddsStrength)
{
  // The BD example at 0.5 MPa as shipped (kappa = 10000, the compliant ring, the damping in
  // the field frame, compaction at Table 2's friction mu = 0.5) on 150 grains: the paper's
  // Fig. 19 behaviour, contraction first, then dilation, and a peak followed by softening.
  // A sample this small follows the path a few collapse events choose (measured on four
  // seeds: one still contracting at 12 %, by 3.1 %, the others dilating by 0.4-1.4 % after
  // their largest contraction; one peaking at 12.0 %), so the behaviour is checked on the
  // mean over three seeds, as one reads a small sample's test.
  // And a phi_max range from the friction: the same grains without contact friction are
  // weaker (phi_0, their interlocking alone), and friction adds less than its own angle
  // atan(mu) to that. The upper bound is a heuristic of the stress-dilatancy kind (each
  // contact force leans from its normal by at most atan(mu)), not a theorem: it fails a
  // sample whose strength does not come from its contacts, e.g. one locked by its boundary.
  const std::vector<int> seeds = {1194, 2, 3};
  ShearSummary mean;
  double phi_with = 0.0;
  for (const int seed : seeds)
  {
    const ExampleShear one = shear_bd_example(150, {"seed=" + std::to_string(seed)});
    for (const StageReport& st : one.report.stages)
      EXPECT_TRUE(st.reached) << st.name << " stopped at max_cycles (seed " << seed << ")";
    const double w = 1.0 / static_cast<double>(seeds.size());
    mean.max_volumetric_strain += w * one.shear.max_volumetric_strain;
    mean.final_volumetric_strain += w * one.shear.final_volumetric_strain;
    mean.residual_deviatoric += w * one.shear.residual_deviatoric / one.shear.peak_deviatoric;
    mean.axial_strain_at_peak += w * one.shear.axial_strain_at_peak;
    mean.max_friction_angle += w * one.shear.max_friction_angle;
    if (seed == seeds.front())
      phi_with = one.shear.max_friction_angle * kDeg;
  }
  // Reason: over 1000 DEM cycles the volumetric strain of 150 grains in the ring moves by
  // 0.025 % on average (a grain joining or leaving the ring); four times that is a volume
  // change, not noise.
  constexpr double kVolumeMargin = 1e-3;
  EXPECT_GT(mean.max_volumetric_strain, kVolumeMargin) << "contracts first";
  EXPECT_LT(mean.final_volumetric_strain, mean.max_volumetric_strain - kVolumeMargin)
      << "then dilates";
  EXPECT_LT(mean.residual_deviatoric, 1.0) << "softens after its peak (residual / peak)";
  EXPECT_LT(mean.axial_strain_at_peak, 0.12) << "the peak comes before the end of the shear";

  const ExampleShear without = shear_bd_example(
      150, {"seed=" + std::to_string(seeds.front()), "effects.friction.coefficient=0"});
  const double phi_0 = without.shear.max_friction_angle * kDeg;
  const double phi_mu = std::atan(0.5) * kDeg;
  EXPECT_GT(phi_with, phi_0);
  EXPECT_LT(phi_with, phi_0 + phi_mu);
}
