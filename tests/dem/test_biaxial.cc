// A reduced biaxial test, run as a user runs it (scene file -> Simulation), checking the
// stress path of the paper's protocol: the servo holds sigma_2 at the confining pressure
// while sigma_1 rises to a peak.
#include "rubble/dem/register.h"
#include "rubble/io/scene_reader.h"
#include "rubble/simulation.h"

#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>

using namespace rubble;

namespace
{
constexpr double kDeg = 180.0 / 3.14159265358979323846;

RunReport run_reduced_biaxial(const std::vector<std::string>& overrides = {})
{
  const std::string file =
      std::string(std::getenv("RUBBLE_SOURCE_DIR")) + "/tests/data/reduced_biaxial.toml";
  const SceneDef scene = io::read_scene_file(file, overrides);
  BackendRegistry registry;
  dem::register_engines(registry);
  return Simulation(scene, registry).run();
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

  // sigma_2 within 2 % of the confining pressure, as a running mean over 250 cycles:
  // single snapshots of a 120-grain sample fluctuate by several %.
  constexpr double kConfiningTolerance = 0.02;
  constexpr std::size_t kWindow = 250 / kCheckInterval;
  for (std::size_t i = 0; i + kWindow <= s.size(); ++i)
  {
    double mean = 0.0;
    for (std::size_t k = i; k < i + kWindow; ++k)
      mean += s[k].sigma_2 / kWindow;
    EXPECT_NEAR(mean / p, 1.0, kConfiningTolerance) << "at axial strain " << s[i].axial_strain;
  }

  // sigma_1 rises to a peak: from sigma_2 at the start to a mobilized friction angle of
  // frictional angular grains (mu = 0.5, Table 2). The bounds are wide on purpose: a sample
  // this small has no sharp peak (its curve plateaus with fluctuations of a few degrees),
  // and its boundary layer is a large part of it (measured: 19 degrees in the ring, 24
  // between servo walls; 24-25 for 1194 grains). Without friction it gives about 10.
  const ShearSummary sum = summarize_shear(r.samples, shear);
  EXPECT_NEAR(s.front().deviatoric / p, 0.0, 0.05);
  EXPECT_GT(sum.max_friction_angle * kDeg, 15.0);
  EXPECT_LT(sum.max_friction_angle * kDeg, 45.0);
  EXPECT_GT(sum.peak_deviatoric, 0.4 * p);
  // Contraction first (the paper's Fig. 19).
  EXPECT_GT(sum.max_volumetric_strain, 0.0);
  // Quasi-static: the inertial number of the shear is reported and small.
  EXPECT_GT(r.stages[shear].inertial_number, 0.0);
  EXPECT_LT(r.stages[shear].inertial_number, 2e-3);
}
