// Checkpoints of a loading stage in progress (issue 13): the polygon engine and the stage
// runner write their states in the middle of a biaxial shear; a new engine and runner
// restored from them finish the stage with the same samples, report and particles, to the
// bit, as the run that was never interrupted.
#include "interfaces/boundary_stress.h"
#include "rubble/dem/polygon_engine.h"
#include "rubble/error.h"
#include "rubble/stage_runner.h"
#include "rubble/state_io.h"

#include <chrono>
#include <gtest/gtest.h>
#include <vector>

using namespace rubble;
using rubble::dem::PolygonEngine;
using rubble::dem::PolygonEngineDef;

namespace
{
constexpr double kPressure = 1.0e6; // Pa

/// 60 grains: compaction, hydrostatic loading, and a shear to 2 % on the compliant ring.
SceneDef scene_with_shear()
{
  SceneDef scene = rubble::testing::small_sample_scene(BoundaryType::rubber_ring, kPressure);
  scene.dem.ring_stiffness = 100.0 * kPressure * scene.dem.thickness;
  scene.effects.local_damping = LocalDampingDef{0.7};
  scene.stages[1].max_cycles = 60000;
  StageDef shear;
  shear.name = "shear";
  shear.type = StageType::biaxial_shear;
  shear.confining_pressure = kPressure;
  shear.axial_strain_rate = 0.2;
  shear.max_axial_strain = 0.02;
  shear.max_cycles = 200000;
  scene.stages.push_back(shear);
  return scene;
}

void expect_same_samples(const std::vector<StageSample>& a, const std::vector<StageSample>& b)
{
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
  {
    ASSERT_EQ(a[k].cycle, b[k].cycle) << "sample " << k;
    ASSERT_EQ(a[k].time, b[k].time) << "sample " << k;
    ASSERT_EQ(a[k].axial_strain, b[k].axial_strain) << "sample " << k;
    ASSERT_EQ(a[k].volumetric_strain, b[k].volumetric_strain) << "sample " << k;
    ASSERT_EQ(a[k].sigma_1, b[k].sigma_1) << "sample " << k;
    ASSERT_EQ(a[k].sigma_2, b[k].sigma_2) << "sample " << k;
    ASSERT_EQ(a[k].void_ratio, b[k].void_ratio) << "sample " << k;
    ASSERT_EQ(a[k].unbalanced, b[k].unbalanced) << "sample " << k;
    ASSERT_EQ(a[k].kinetic_energy, b[k].kinetic_energy) << "sample " << k;
  }
}
} // namespace

TEST(Checkpoint, AShearResumedFromItsMiddleEndsAsTheUninterruptedOne)
{
  const SceneDef scene = scene_with_shear();
  const PolygonEngineDef def = PolygonEngineDef::from_scene(scene);
  PolygonEngine a(def);
  rubble::testing::add_small_sample(a);
  a.set_boundary(BoundaryType::rubber_ring);
  StageRunner runner_a(a, scene);
  std::vector<StageSample> samples;
  ASSERT_TRUE(runner_a.run(0, samples).reached);
  ASSERT_TRUE(runner_a.run(1, samples).reached);

  // The shear, with the states written at its 77th check (not a multiple of the ring's
  // refresh: the checkpoint falls between two).
  StateWriter w;
  std::size_t samples_at_checkpoint = 0;
  int checks = 0;
  auto at_check = [&]
  {
    if (++checks != 77)
      return;
    a.save_state(w);
    runner_a.save_state(w);
    samples_at_checkpoint = samples.size();
  };
  const auto clock = [] { return std::chrono::steady_clock::now(); };
  const auto seconds = [](auto d) { return std::chrono::duration<double>(d).count(); };
  const auto start_a = clock();
  const StageReport shear_a = runner_a.run(2, samples, {}, {}, at_check);
  const double elapsed_a = seconds(clock() - start_a);
  ASSERT_TRUE(shear_a.reached);
  ASSERT_GT(samples_at_checkpoint, 0u)
      << "the shear ended before its 77th check, after " << shear_a.cycles << " cycles";

  PolygonEngine b(def);
  StateReader r(w.bytes());
  b.restore_state(r);
  StageRunner runner_b(b, scene);
  runner_b.restore_state(r);
  EXPECT_TRUE(r.done());
  std::vector<StageSample> samples_b(
      samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(samples_at_checkpoint));
  const auto start_b = clock();
  const StageReport shear_b = runner_b.resume(samples_b);
  const double elapsed_b = seconds(clock() - start_b);

  expect_same_samples(samples, samples_b);
  EXPECT_EQ(shear_a.cycles, shear_b.cycles);
  EXPECT_EQ(shear_a.reached, shear_b.reached);
  EXPECT_EQ(shear_a.sigma_1_end, shear_b.sigma_1_end);
  EXPECT_EQ(shear_a.void_ratio_end, shear_b.void_ratio_end);
  EXPECT_EQ(shear_a.inertial_number, shear_b.inertial_number);
  EXPECT_GT(shear_a.transit_stress_ratio, 0.0);
  EXPECT_EQ(shear_a.transit_stress_ratio, shear_b.transit_stress_ratio);
  // The stage's wall time: within the call's; the resumed stage's holds the 77 checks before
  // the checkpoint too, so it is more than the resume took.
  EXPECT_GT(shear_a.wall_seconds, 0.0);
  EXPECT_LE(shear_a.wall_seconds, elapsed_a);
  EXPECT_GT(shear_b.wall_seconds, elapsed_b);
  std::vector<ParticleState> sa, sb;
  a.particle_states(sa);
  b.particle_states(sb);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k)
  {
    EXPECT_EQ(sa[k].position.x(), sb[k].position.x()) << "particle " << k;
    EXPECT_EQ(sa[k].angle, sb[k].angle) << "particle " << k;
  }
}

TEST(Checkpoint, ResumeWithoutAStageInProgressIsRefused)
{
  const SceneDef scene = scene_with_shear();
  PolygonEngine e(PolygonEngineDef::from_scene(scene));
  rubble::testing::add_small_sample(e);
  e.set_boundary(BoundaryType::rubber_ring);
  StageRunner runner(e, scene);
  StateWriter w;
  runner.save_state(w); // between stages: no stage in progress
  StageRunner other(e, scene);
  StateReader r(w.bytes());
  other.restore_state(r);
  std::vector<StageSample> samples;
  EXPECT_THROW(other.resume(samples), Error);
}
