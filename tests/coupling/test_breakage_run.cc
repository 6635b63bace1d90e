// A small BE run, as a user runs it (scene file -> Simulation with the polygon engine and the
// XFEM solver): grains really break, area is conserved, and nothing becomes non-finite.
#include "rubble/breakage_measures.h"
#include "rubble/dem/register.h"
#include "rubble/fem/register.h"
#include "rubble/fem/xfem_solver.h"
#include "rubble/io/result_writer.h"
#include "rubble/io/scene_reader.h"
#include "rubble/io/staged_output.h"
#include "rubble/simulation.h"
#include "rubble/state_io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

using namespace rubble;

namespace
{
/// The reduced BE scene (tests/data/reduced_breakage.toml), as a user runs it.
SceneDef reduced_breakage_scene()
{
  const std::string file =
      std::string(std::getenv("RUBBLE_SOURCE_DIR")) + "/tests/data/reduced_breakage.toml";
  return io::read_scene_file(file, {});
}

/// The built-in backends.
BackendRegistry builtin_backends()
{
  BackendRegistry registry;
  dem::register_engines(registry);
  fem::register_solvers(registry);
  return registry;
}
} // namespace

TEST(BreakageRun, GrainsBreakAndAreaIsConserved)
{
  // Physical fragment masses: the time bookkeeping checked at the end needs fragments that
  // shrink the time step (dem.fragment_mass_floor would keep it).
  SceneDef scene = reduced_breakage_scene();
  scene.dem.fragment_mass_floor = 0.0;
  const BackendRegistry registry = builtin_backends();
  const RunReport r = Simulation(scene, registry).run();

  ASSERT_TRUE(r.crack_solver_built);
  for (const StageReport& s : r.stages)
    EXPECT_TRUE(s.reached) << s.name << " stopped at max_cycles";
  EXPECT_GT(r.breakage.broken, 0) << "the weak rock should break within 4 % of shear";
  EXPECT_GT(r.stages.back().breakage_rounds, 0);
  // Each event replaces one particle by two.
  EXPECT_EQ(r.final_shapes.size(), r.particles.shapes.size() + r.breakage.broken);
  // Grains broken: at least one, at most one per event. Each event turns one particle into
  // two, so the fragments at the end number the events plus the grains they came from.
  const int grains = grains_broken(r.particles.shapes.size(), r.final_fragment);
  EXPECT_GT(grains, 0);
  EXPECT_LE(grains, r.breakage.broken);
  const auto pieces = std::count(r.final_fragment.begin(), r.final_fragment.end(), char{1});
  EXPECT_EQ(pieces, r.breakage.broken + grains);

  // Area: the pieces of every split add up to their parent (rubble::split, 1e-12), over at
  // most a few dozen events: 1e-10 of the total.
  constexpr double kAreaTolerance = 1e-10;
  double area = 0.0;
  for (const ConvexPolygon& p : r.final_shapes)
    area += p.area();
  EXPECT_NEAR(area, r.solid_area, kAreaTolerance * r.solid_area);

  // No fragment below the breakable size was made from a fragment below it: every piece is
  // at least min_fragment_fraction of a parent that was at least min_diameter across.
  const double d_min = scene.effects.breakage->min_diameter;
  const double a_min =
      scene.effects.breakage->min_fragment_fraction * 3.14159265358979 / 4 * d_min * d_min;
  for (const ConvexPolygon& p : r.final_shapes)
    EXPECT_GT(p.area(), a_min);

  for (const StageSample& x : r.samples)
  {
    ASSERT_TRUE(std::isfinite(x.sigma_1) && std::isfinite(x.sigma_2) &&
                std::isfinite(x.kinetic_energy))
        << "at cycle " << x.cycle;
    EXPECT_GE(x.n_broken, 0);
  }
  EXPECT_EQ(r.samples.back().n_broken, r.breakage.broken);

  // The breakage measures: grains broke, so the sample sieves finer (Bg > 0), the paths of
  // the grains that broke end early, and the sub-circles are sampled with every shear sample.
  EXPECT_GT(sieve_analysis(sieved_grains(r.particles.shapes), sieved_grains(r.final_shapes),
                           scene.output.sieve_sizes)
                .marsal_bg,
            0.0);
  int broke = 0, fragments = 0;
  for (const Trajectory& t : trajectories(r.trajectory_frames))
  {
    broke += t.fate == TrajectoryFate::broke;
    fragments += t.fate == TrajectoryFate::fragment;
  }
  EXPECT_GT(broke, 0);
  EXPECT_LE(broke, r.breakage.broken);
  EXPECT_GE(fragments, 2 * broke);
  const int shear = static_cast<int>(r.stages.size()) - 1;
  const auto n_shear = std::count_if(r.samples.begin(), r.samples.end(),
                                     [&](const StageSample& x) { return x.stage == shear; });
  EXPECT_EQ(static_cast<long>(r.sub_circles.size()), static_cast<long>(n_shear));
  EXPECT_EQ(r.samples.back().n_particles, static_cast<int>(r.final_shapes.size()));

  // The snapshot at the start of the shear marks the grains that break later: as many as the
  // trajectories count (two independent bookkeepings: engine ids against centroid paths).
  ASSERT_FALSE(r.networks.empty());
  EXPECT_EQ(std::count(r.networks.front().fate.begin(), r.networks.front().fate.end(),
                       ParticleFate::breaks),
            broke);

  // Simulated time: fragments shrink the time step (dt ~ sqrt(m_min)), and the time is the
  // sum of the steps taken, so it never runs backwards, and the shear lasts exactly what
  // its strain says: eps_a = 1 - exp(-rate t), t = -ln(1 - eps_a) / rate.
  const StageSample* before = nullptr;
  for (const StageSample& x : r.samples)
    if (x.stage < shear && x.cycle > 0)
      before = &x;
  ASSERT_NE(before, nullptr);
  const double dt_start = before->time / static_cast<double>(before->cycle);
  ASSERT_LT(r.time_step, dt_start) << "the test needs fragments that shrink the time step";
  for (std::size_t k = 1; k < r.samples.size(); ++k)
    ASSERT_GE(r.samples[k].time, r.samples[k - 1].time) << "sample " << k;
  const StageSample* first = nullptr;
  for (const StageSample& x : r.samples)
    if (x.stage == shear && !first)
      first = &x;
  const StageDef& st = scene.stages[static_cast<std::size_t>(shear)];
  // Tolerance: the strain is exp of a sum of a few thousand terms; rounding stays below 1e-12
  // relative, far below the 1 % a time taken at the final time step would be off by.
  constexpr double kDurationTolerance = 1e-9;
  const double duration = r.samples.back().time - first->time;
  EXPECT_NEAR(duration, -std::log1p(-r.samples.back().axial_strain) / st.axial_strain_rate,
              kDurationTolerance * duration);
}

TEST(BreakageRun, OneAndTwoThreadsGiveIdenticalRuns)
{
  // The breakage rounds analyse particles in parallel; the coupler gathers results by
  // particle and applies events in id order, so the whole run must not depend on the number
  // of threads: same events, same curves, same final polygons, bit for bit.
  const SceneDef scene = reduced_breakage_scene();
  const BackendRegistry registry = builtin_backends();
  const RunReport one = Simulation(scene, registry, 1).run();
  const RunReport two = Simulation(scene, registry, 2).run();

  ASSERT_GT(one.breakage.broken, 0) << "the comparison needs breakage to happen";
  EXPECT_EQ(one.breakage.broken, two.breakage.broken);
  EXPECT_EQ(one.n_cracked, two.n_cracked);
  ASSERT_EQ(one.samples.size(), two.samples.size());
  for (std::size_t k = 0; k < one.samples.size(); ++k)
  {
    ASSERT_EQ(one.samples[k].sigma_1, two.samples[k].sigma_1) << "sample " << k;
    ASSERT_EQ(one.samples[k].n_broken, two.samples[k].n_broken) << "sample " << k;
  }
  ASSERT_EQ(one.final_shapes.size(), two.final_shapes.size());
  for (std::size_t k = 0; k < one.final_shapes.size(); ++k)
    ASSERT_EQ(one.final_shapes[k].vertices(), two.final_shapes[k].vertices()) << "particle " << k;
}

namespace
{
/// summary.json of `report`, without what measures the machine rather than the run (wall
/// times, peak memory) and the cache budget itself.
nlohmann::json summary_without_timing(const SceneDef& scene, const RunReport& report,
                                      const std::string& name)
{
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("rubble_cache_" + name + "_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  nlohmann::json j;
  {
    io::StagedOutput out(dir, {}, true);
    io::write_results(scene, report, {}, out);
    std::ifstream f(out.path("summary.json"));
    j = nlohmann::json::parse(f);
  }
  std::filesystem::remove_all(dir);
  // Recursively drop the keys that measure time or memory, or name the budget.
  auto strip = [](auto& self, nlohmann::json& v) -> void
  {
    if (v.is_object())
    {
      for (auto it = v.begin(); it != v.end();)
      {
        const std::string& k = it.key();
        if (k.find("wall") != std::string::npos || k.find("peak_rss") != std::string::npos ||
            k.find("cache_mb") != std::string::npos || k == "crack_cache")
          it = v.erase(it);
        else
          self(self, *it++);
      }
    }
    else if (v.is_array())
      for (auto& e : v)
        self(self, e);
  };
  strip(strip, j);
  return j;
}
} // namespace

TEST(BreakageRun, ATinyCacheBudgetOnTwoThreadsGivesTheSameRunAsNoBudgetOnOne)
{
  // crack.cache_mb = 1 holds two or three particle models of the ~120 analysed each round:
  // nearly every analysis rebuilds its model (and the threads evict in whatever order they
  // finish). A model is a function of the particle, its crack and the loads, so the run is
  // the same bit for bit as with an unlimited cache: the same summary.json (wall times and
  // peak memory aside), the same curves and the same final polygons.
  SceneDef unlimited = reduced_breakage_scene();
  unlimited.crack.cache_mb = 0;
  // Sheared to 1.5 % only: the rebuilds make the budgeted run several times slower, and
  // this rock breaks from the first per cent on (93 of 120 grains by 2 %).
  unlimited.stages.back().max_axial_strain = 0.015;
  SceneDef tiny = unlimited;
  tiny.crack.cache_mb = 1;
  const BackendRegistry registry = builtin_backends();
  const RunReport a = Simulation(unlimited, registry, 1).run();
  const RunReport b = Simulation(tiny, registry, 2).run();

  ASSERT_GT(a.breakage.broken, 0) << "the comparison needs breakage to happen";
  EXPECT_EQ(a.breakage.broken, b.breakage.broken);
  EXPECT_EQ(a.breakage.growth_steps, b.breakage.growth_steps);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k)
    ASSERT_EQ(a.samples[k].sigma_1, b.samples[k].sigma_1) << "sample " << k;
  ASSERT_EQ(a.final_shapes.size(), b.final_shapes.size());
  for (std::size_t k = 0; k < a.final_shapes.size(); ++k)
    ASSERT_EQ(a.final_shapes[k].vertices(), b.final_shapes[k].vertices()) << "particle " << k;
  EXPECT_EQ(summary_without_timing(unlimited, a, "unlimited"),
            summary_without_timing(tiny, b, "tiny"));
}

namespace
{
/// An octagon of `size` (m) turned by `turn` (rad), with two balanced pairs of compressive
/// loads of `force` (N) through its centroid, for the cache tests.
struct LoadedParticle
{
  ConvexPolygon shape;
  std::vector<PointLoad> loads;
  CrackHistory history;

  static ConvexPolygon octagon(double size, double turn)
  {
    std::vector<Vec2> v;
    for (int i = 0; i < 8; ++i)
    {
      const double a = turn + 2.0 * M_PI * i / 8;
      v.emplace_back(size * std::cos(a) * 1.2, size * std::sin(a) / 1.2);
    }
    return ConvexPolygon(v).centred();
  }

  LoadedParticle(double size, double turn, double force) : shape(octagon(size, turn))
  {
    const auto& w = shape.vertices();
    const Vec2 p = 0.5 * (w[0] + w[1]), q = 0.5 * (w[2] + w[3]);
    loads = {{p, -force * p.normalized()},
             {-p, force * p.normalized()},
             {q, -0.1 * force * q.normalized()},
             {-q, 0.1 * force * q.normalized()}};
  }
};
} // namespace

TEST(BreakageRun, ARunResumedFromACheckpointAfterABreakageRoundIsTheUninterruptedRun)
{
  // The reduced BE scene to 1.5 %, with force networks, trajectories and sub-circles on the
  // way: its whole state written at the first check right after a breakage round that broke
  // grains (mid-shear), and a new simulation, on two threads, started from it. Everything
  // it reports is the uninterrupted run's.
  SceneDef scene = reduced_breakage_scene();
  scene.stages.back().max_axial_strain = 0.015;
  scene.output.force_network_strains = {0.0, 0.004, 0.012};
  scene.output.trajectory_strain_step = 0.003;
  scene.output.sub_circle_radii = {0.15, 0.3};
  const BackendRegistry registry = builtin_backends();

  Simulation a(scene, registry, 1);
  StateWriter w;
  int broken_before = 0;
  bool written = false;
  std::int64_t written_at = 0;
  a.set_check_hook(
      [&](const RunProgress& p)
      {
        if (written || p.stage_number != 4)
          return;
        if (p.sample->n_broken > broken_before && broken_before > 0)
        {
          a.write_state(w);
          written = true;
          written_at = p.sample->cycle;
        }
        broken_before = p.sample->n_broken;
      });
  const RunReport one = a.run();
  ASSERT_TRUE(written) << "no second breakage round broke grains before 1.5 %";

  Simulation b(scene, registry, 2);
  const auto resumed_at = std::chrono::steady_clock::now();
  StateReader r(w.bytes());
  b.start_from(r);
  EXPECT_TRUE(r.done());
  while (!b.stages_done())
    b.run_stage();
  const RunReport two = b.finish();
  const double resume_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - resumed_at).count();
  // The resumed run's wall time holds the time before the checkpoint, as its stages' do: it
  // is more than the resume took, and no less than its stages'.
  double stages_seconds = 0.0;
  for (const StageReport& st : two.stages)
    stages_seconds += st.wall_seconds;
  EXPECT_GT(two.wall_seconds, resume_seconds);
  EXPECT_GE(two.wall_seconds, stages_seconds);

  EXPECT_GT(one.breakage.broken, broken_before)
      << "breakage after the checkpoint, at cycle " << written_at;
  EXPECT_EQ(summary_without_timing(scene, one, "resume_a"),
            summary_without_timing(scene, two, "resume_b"));
  ASSERT_EQ(one.samples.size(), two.samples.size());
  for (std::size_t k = 0; k < one.samples.size(); ++k)
  {
    ASSERT_EQ(one.samples[k].sigma_1, two.samples[k].sigma_1) << "sample " << k;
    ASSERT_EQ(one.samples[k].void_ratio, two.samples[k].void_ratio) << "sample " << k;
    ASSERT_EQ(one.samples[k].n_broken, two.samples[k].n_broken) << "sample " << k;
  }
  ASSERT_EQ(one.final_shapes.size(), two.final_shapes.size());
  for (std::size_t k = 0; k < one.final_shapes.size(); ++k)
    ASSERT_EQ(one.final_shapes[k].vertices(), two.final_shapes[k].vertices()) << "particle " << k;
  EXPECT_EQ(one.final_fragment, two.final_fragment);
  ASSERT_EQ(one.networks.size(), two.networks.size());
  for (std::size_t k = 0; k < one.networks.size(); ++k)
  {
    EXPECT_EQ(one.networks[k].fate, two.networks[k].fate) << "network " << k;
    EXPECT_EQ(one.networks[k].cracks, two.networks[k].cracks) << "network " << k;
  }
  EXPECT_EQ(one.trajectory_frames.size(), two.trajectory_frames.size());
  EXPECT_EQ(one.sub_circles.size(), two.sub_circles.size());
}

TEST(XfemCache, TheBudgetIsRespectedAndEvictedModelsGiveTheSameResults)
{
  // 16 particles, analysed in 3 rounds with loads growing so that some crack, by a solver
  // with no budget and one with 1 MB (a few models). After every analysis the budgeted cache
  // holds at most its budget, or only the model just used (which is kept for
  // XfemSolver::model even when it alone is larger); the results agree bit for bit.
  CrackDef def;
  def.cache_mb = 0;
  fem::XfemSolver unlimited(def);
  def.cache_mb = 1;
  fem::XfemSolver budgeted(def);
  const std::size_t budget = std::size_t{1} << 20;
  ASSERT_EQ(budgeted.cache_stats().budget_bytes, budget);
  ASSERT_EQ(unlimited.cache_stats().budget_bytes, 0u);

  MaterialDef rock;
  rock.ucs = 30e6;
  std::vector<LoadedParticle> particles;
  for (int k = 0; k < 16; ++k)
    particles.emplace_back(0.02 + 0.001 * k, 0.3 * k, 0.0);
  std::size_t largest = 0;
  int cracked = 0;
  for (int round = 0; round < 3; ++round)
    for (std::size_t k = 0; k < particles.size(); ++k)
    {
      LoadedParticle& p = particles[k];
      const LoadedParticle scaled(0.02 + 0.001 * static_cast<double>(k),
                                  0.3 * static_cast<double>(k), 1.5e5 * (1.0 + round));
      CrackAnalysisInput in;
      in.id = {static_cast<std::uint32_t>(k), 0};
      in.shape = &p.shape;
      in.material = &rock;
      in.history = &p.history;
      in.loads = scaled.loads;
      const CrackResult ra = unlimited.analyse(in);
      const CrackResult rb = budgeted.analyse(in);
      ASSERT_EQ(ra.outcome, rb.outcome) << "particle " << k << ", round " << round;
      ASSERT_EQ(ra.history.path, rb.history.path) << "particle " << k << ", round " << round;
      ASSERT_EQ(ra.n_solves, rb.n_solves);
      ASSERT_EQ(ra.n_growth_steps, rb.n_growth_steps);
      ASSERT_NE(budgeted.model(in.id), nullptr) << "the model just used is kept";
      largest = std::max(largest, budgeted.model(in.id)->memory_bytes());
      const auto s = budgeted.cache_stats();
      EXPECT_TRUE(s.bytes <= budget || s.models == 1)
          << s.bytes << " bytes in " << s.models << " models";
      cracked += ra.outcome != CrackOutcome::no_crack;
      if (ra.outcome == CrackOutcome::stopped)
        p.history = ra.history;
    }
  ASSERT_GT(cracked, 0) << "the comparison needs some cracks";
  const auto s = budgeted.cache_stats();
  EXPECT_LE(s.peak_bytes, budget + largest);
  EXPECT_GT(s.evictions, 0u);
  EXPECT_GT(s.builds, particles.size()) << "evicted models are rebuilt";
  const auto u = unlimited.cache_stats();
  EXPECT_EQ(u.evictions, 0u);
  EXPECT_EQ(u.models, particles.size());
  // A 120-cell model: tens of kB to a few MB (measured as 0.4-0.5 MB of RSS per particle).
  EXPECT_GT(largest, 20'000u);
  EXPECT_LT(largest, 5'000'000u);
  // forget() frees a model and its bytes.
  const std::size_t before = u.bytes;
  const std::size_t one = unlimited.model({0, 0})->memory_bytes();
  unlimited.forget({0, 0});
  EXPECT_EQ(unlimited.model({0, 0}), nullptr);
  EXPECT_EQ(unlimited.cache_stats().bytes, before - one);
  EXPECT_EQ(unlimited.cache_stats().models, particles.size() - 1);
}

TEST(XfemCache, ABudgetBelowTheRoundKeepsPartOfItCachedAndLetsStaleModelsGo)
{
  // The coupler analyses its particles in the same order every round: a cyclic scan. With a
  // budget for C models of a round of N > C, least-recently-used eviction rebuilds all N
  // every round (each model is dropped just before it is needed again); the cache's policy
  // keeps about C - 1 of them. When part of the particles stops being analysed (they joined
  // the boundary), their models go stale and make room for the ones still analysed.
  CrackDef def;
  def.cache_mb = 1; // about 7 models of 120 cells
  fem::XfemSolver solver(def);
  const std::size_t budget = std::size_t{1} << 20;
  MaterialDef rock;
  rock.ucs = 150e6;
  constexpr int kParticles = 24;
  std::vector<LoadedParticle> particles;
  for (int k = 0; k < kParticles; ++k)
    particles.emplace_back(0.02 + 0.0005 * k, 0.3 * k, 2e4); // loads far below failure
  std::size_t largest = 0;
  auto round = [&](int first, int last)
  {
    const std::size_t before = solver.cache_stats().builds;
    for (int k = first; k < last; ++k)
    {
      LoadedParticle& p = particles[static_cast<std::size_t>(k)];
      CrackAnalysisInput in;
      in.id = {static_cast<std::uint32_t>(k), 0};
      in.shape = &p.shape;
      in.material = &rock;
      in.history = &p.history;
      in.loads = p.loads;
      EXPECT_EQ(solver.analyse(in).outcome, CrackOutcome::no_crack);
      largest = std::max(largest, solver.model(in.id)->memory_bytes());
      const auto s = solver.cache_stats();
      EXPECT_LE(s.bytes, budget + largest);
    }
    return static_cast<int>(solver.cache_stats().builds - before);
  };
  EXPECT_EQ(round(0, kParticles), kParticles) << "the first round builds every model";
  // C: the models that surely fit (each is at most `largest`).
  const int fit = static_cast<int>(budget / largest);
  ASSERT_GE(fit, 3) << "the test needs a budget of several models";
  ASSERT_LT(fit, kParticles / 2) << "and a round several times the budget";
  for (int r = 0; r < 3; ++r)
    EXPECT_LE(round(0, kParticles), kParticles - (fit - 1)) << "round " << r + 2;
  // Only the second half is analysed from now on. Its models replace the first half's once
  // those are stale: unused for two analyses per live particle, 2 x 24 = 48 analyses, four
  // rounds of 12.
  for (int r = 0; r < 5; ++r)
    round(kParticles / 2, kParticles);
  for (int r = 0; r < 3; ++r)
    EXPECT_LE(round(kParticles / 2, kParticles), kParticles / 2 - (fit - 1))
        << "second half, round " << r + 6;
  EXPECT_GT(solver.cache_stats().evictions, 0u);
}
