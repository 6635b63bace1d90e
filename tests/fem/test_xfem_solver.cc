// XfemSolver (the CrackSolver "xfem"): the contract of crack_solver.h, the Brazilian disk
// breaking along its loaded diameter, a stopped crack resuming, the cache, and the
// stability cases (0 or 1 contacts, tiny and slender particles).
#include "fem/xfem_test_util.h"
#include "rubble/backend_registry.h"
#include "rubble/error.h"
#include "rubble/fem/fem_line_solver.h"
#include "rubble/fem/register.h"
#include "rubble/fem/xfem_solver.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/random.h"

#include <cmath>
#include <gtest/gtest.h>
#include <thread>
#include <tuple>

namespace rubble::fem
{
namespace
{
using rubble::testing::regular;
using rubble::testing::sandstone;

/// The Brazilian set-up of §3.4: 20-gon, D = 100 mm, t = 50 mm, diametral load P.
struct Brazilian
{
  ConvexPolygon disk = regular(20, 0.05);
  MaterialDef material = sandstone();
  CrackHistory history;
  double t = 0.05;

  CrackAnalysisInput input(double P, ParticleId id = {1, 0})
  {
    CrackAnalysisInput in;
    in.id = id;
    in.shape = &disk;
    in.material = &material;
    in.thickness = t;
    in.history = &history;
    in.loads = {{{0, 0.05}, {0, -P}}, {{0, -0.05}, {0, P}}};
    return in;
  }
};

/// Area conservation of a split, relative: geometry/split.h promises 1e-12.
constexpr double kSplitArea = 1e-12;

TEST(XfemSolver, FewerThanTwoLoadsIsNoCrack)
{
  XfemSolver solver{CrackDef{}};
  Brazilian b;
  CrackAnalysisInput in = b.input(1e6);
  in.loads.resize(1);
  CrackResult r = solver.analyse(in);
  EXPECT_EQ(r.outcome, CrackOutcome::no_crack);
  EXPECT_EQ(r.n_solves, 0);
  in.loads.clear();
  EXPECT_EQ(solver.analyse(in).outcome, CrackOutcome::no_crack);
}

TEST(XfemSolver, LowLoadIsNoCrack)
{
  XfemSolver solver{CrackDef{}};
  Brazilian b;
  const CrackResult r = solver.analyse(b.input(1.0e3));
  EXPECT_EQ(r.outcome, CrackOutcome::no_crack);
  EXPECT_TRUE(r.history.empty());
  EXPECT_EQ(r.n_solves, 1);
}

/// N: the diametral point load at which Hoek-Brown fails the centre of the Brazilian disk,
/// where sigma_1 = 3 |sigma_3| = 6P / (pi D t): |sigma_3| = s = ucs (sqrt(mi^2 + 64) - mi) / 32.
double brazilian_centre_load(const MaterialDef& m, double D, double t)
{
  const double mi = m.hoek_brown_mi;
  const double s = m.ucs * (std::sqrt(mi * mi + 64.0) - mi) / 32.0;
  return s * M_PI * D * t / 2.0;
}

/// 1: the load of the default rule's Brazilian tests, above the centre's failure load by
/// more than the averaging's smoothing of the centre's stress gradient (a few %) and the
/// 121-cell mesh's centre-stress error (1.2 %, test_xfem_model).
constexpr double kAboveCentreLoad = 1.1;
/// Cells of the default rule's Brazilian tests: the rule resolves its averaging radius R
/// (9.5 mm for this sandstone) when h <= R / 2, here 400 cells (h = 4.4 mm); at 121 cells
/// (h = 8 mm = 0.85 R) a crack from the centre stops under a point load (measured).
constexpr unsigned kResolvedCells = 400;
/// In elements: the crack starts through a cell centroid, which on this structured mesh lies
/// up to 0.7 h off the loaded axis, and then follows the axis.
constexpr double kStartOffset = 0.75;
TEST(XfemSolver, BrazilianCrackStartsAtCentreAndFollowsLoadedDiameter)
{
  // The paper's rule at 80 kN: sigma_x at the centre = 2P / (pi D t) = 10.2 MPa > sigma_t =
  // sigma_ci / m_i = 8.1 MPa; the centre fails first, and the crack runs along the vertical
  // diameter.
  CrackDef paper_def;
  paper_def.growth = CrackGrowth::paper;
  XfemSolver paper{paper_def};
  Brazilian b;
  const double h = std::sqrt(b.disk.area() / 121.0);
  {
    const CrackResult r = paper.analyse(b.input(8.0e4));
    ASSERT_NE(r.outcome, CrackOutcome::no_crack);
    double y_min = 0.0, y_max = 0.0;
    for (const Vec2& p : r.history.path)
    {
      EXPECT_LT(std::abs(p.x()), 0.25 * h) << p.transpose();
      y_min = std::min(y_min, p.y());
      y_max = std::max(y_max, p.y());
    }
    // It crosses the centre and runs through at least 3/4 of the diameter.
    EXPECT_LT(y_min, -0.375 * 0.1);
    EXPECT_GT(y_max, 0.375 * 0.1);
  }
  // The default rule, just above the centre's failure load: it starts within an element of
  // the centre and runs straight along the loaded diameter, through the disk.
  CrackDef def;
  def.target_elements = kResolvedCells;
  XfemSolver solver{def};
  const double hr = std::sqrt(b.disk.area() / kResolvedCells);
  const double P = kAboveCentreLoad * brazilian_centre_load(b.material, 0.1, b.t);
  const CrackResult r = solver.analyse(b.input(P));
  ASSERT_NE(r.outcome, CrackOutcome::no_crack);
  EXPECT_LT(r.start_point.norm(), hr) << r.start_point.transpose();
  double y_min = 0.0, y_max = 0.0;
  for (const Vec2& p : r.history.path)
  {
    EXPECT_LT(std::abs(p.x()), kStartOffset * hr) << p.transpose();
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
  EXPECT_LT(y_min, -0.375 * 0.1);
  EXPECT_GT(y_max, 0.375 * 0.1);
  // Below the centre's failure load (by the same margin) nothing cracks.
  XfemSolver below{def};
  Brazilian b2;
  EXPECT_EQ(below.analyse(b2.input(P / kAboveCentreLoad / kAboveCentreLoad)).outcome,
            CrackOutcome::no_crack);
}

TEST(XfemSolver, BrazilianCrackIsTheSameUnderThePapersSupports)
{
  // Balanced loads: the statically determinate supports (pin and roller at the two load
  // points) give the same stress field, hence the same crack, as inertia relief.
  CrackDef determinate;
  determinate.support = SupportScheme::statically_determinate;
  XfemSolver paper{determinate};
  XfemSolver relief{CrackDef{}};
  Brazilian b;
  const CrackResult r1 = paper.analyse(b.input(8.0e4));
  const CrackResult r2 = relief.analyse(b.input(8.0e4));
  ASSERT_EQ(r1.outcome, r2.outcome);
  ASSERT_EQ(r1.history.path.size(), r2.history.path.size());
  // Same path to the solver's rounding: the fields agree to ~1e-9 relative, and a growth
  // direction moves a crack point by at most that times an element.
  for (std::size_t i = 0; i < r1.history.path.size(); ++i)
    EXPECT_LT((r1.history.path[i] - r2.history.path[i]).norm(), 1e-8);
}

TEST(XfemSolver, BrazilianDiskBreaksIntoHalvesAlongLoadedDiameter)
{
  // The paper's rule, point loads: the last ligament under each load is in confined
  // compression; it fails (Hoek-Brown shear) at about twice the load that starts the crack.
  // The default rule: the crack that starts at the centre runs through the compressed
  // ligaments on the energy it released (run-arrest): the disk splits at the cracking load.
  Brazilian b;
  CrackDef paper_def;
  paper_def.growth = CrackGrowth::paper;
  CrackDef resolved;
  resolved.target_elements = kResolvedCells;
  const double p_default = kAboveCentreLoad * brazilian_centre_load(b.material, 0.1, b.t);
  // (rule, load, path tolerances inside and at the ends in elements, cells: the 20-gon's
  // default mesh has 11 x 11)
  for (const auto& [def, P, inner, ends, cells] :
       {std::tuple{paper_def, 3.0e5, 0.25, 0.5, 121.0},
        std::tuple{resolved, p_default, kStartOffset, kStartOffset, double(kResolvedCells)}})
  {
    const double h = std::sqrt(b.disk.area() / cells);
    XfemSolver solver{def};
    b.history = {};
    const CrackResult r = solver.analyse(b.input(P));
    ASSERT_EQ(r.outcome, CrackOutcome::broken) << P;
    ASSERT_TRUE(r.piece_a && r.piece_b);
    EXPECT_NEAR(r.piece_a->area() + r.piece_b->area(), b.disk.area(), kSplitArea * b.disk.area());
    // Inside, the path stays within `inner` elements of the diameter; its ends (the paper's:
    // where the last ligament fails in shear beside the load point) within `ends`.
    const auto& path = r.history.path;
    for (std::size_t i = 0; i < path.size(); ++i)
    {
      const bool end = i == 0 || i + 1 == path.size();
      EXPECT_LT(std::abs(path[i].x()), (end ? ends : inner) * h) << path[i].transpose();
    }
    // Halves: the split line is within that distance of the diameter, so each piece is
    // within that distance x D of half the disk.
    EXPECT_NEAR(r.piece_a->area(), 0.5 * b.disk.area(), ends * h * 0.1);
    EXPECT_GT(r.n_solves, 2);
  }
}

TEST(XfemSolver, ACrackThroughTheParticleIsNotSolvedAgain)
{
  // A caller that kept a crack splitting the particle (the coupler refuses sliver splits)
  // and analyses it again: the pieces are held by nothing, so a solve would meet a singular
  // matrix. The solver reports the break along the crack again, with no solve, and the
  // pieces of the first analysis.
  Brazilian b;
  CrackDef resolved;
  resolved.target_elements = kResolvedCells;
  XfemSolver solver{resolved};
  const double P = kAboveCentreLoad * brazilian_centre_load(b.material, 0.1, b.t);
  const CrackResult first = solver.analyse(b.input(P));
  ASSERT_EQ(first.outcome, CrackOutcome::broken);
  b.history = first.history;
  CrackResult again;
  ASSERT_NO_THROW(again = solver.analyse(b.input(P)));
  EXPECT_EQ(again.outcome, CrackOutcome::broken);
  EXPECT_EQ(again.n_solves, 0);
  EXPECT_EQ(again.history.path, first.history.path);
  ASSERT_TRUE(again.piece_a && again.piece_b);
  EXPECT_NEAR(again.piece_a->area(), first.piece_a->area(), kSplitArea * b.disk.area());
  EXPECT_NEAR(again.piece_b->area(), first.piece_b->area(), kSplitArea * b.disk.area());
}

TEST(XfemSolver, StoppedCrackIsTheNextStart)
{
  // A crack limited to one growth step stops inside; analysing again resumes from it.
  XfemOptions options;
  options.max_growth_steps = 1;
  XfemSolver solver{CrackDef{}, options};
  Brazilian b;
  const CrackResult first = solver.analyse(b.input(3.0e5));
  ASSERT_EQ(first.outcome, CrackOutcome::stopped);
  ASSERT_GE(first.history.path.size(), 2u);
  b.history = first.history;
  const CrackResult second = solver.analyse(b.input(3.0e5));
  EXPECT_NE(second.outcome, CrackOutcome::no_crack);
  EXPECT_GT(second.history.path.size(), first.history.path.size());
  // The old path is part of the new one.
  for (const Vec2& p : first.history.path)
  {
    bool found = false;
    for (const Vec2& q : second.history.path)
      found = found || (p - q).norm() < 1e-12;
    EXPECT_TRUE(found);
  }
}

TEST(XfemSolver, CachedReanalysisEqualsFreshAnalysis)
{
  XfemSolver cached{CrackDef{}};
  Brazilian b;
  cached.analyse(b.input(1.0e3));
  const XfemAnalysisDetail again = cached.analyse_detailed(b.input(2.0e3));
  XfemSolver fresh{CrackDef{}};
  const XfemAnalysisDetail reference = fresh.analyse_detailed(b.input(2.0e3));
  ASSERT_EQ(again.elements.size(), reference.elements.size());
  for (std::size_t c = 0; c < again.elements.size(); ++c)
    EXPECT_LT((again.elements[c].stress - reference.elements[c].stress).norm(),
              1e-9 * reference.elements[c].stress.norm() + 1e-6);
  ASSERT_NE(cached.model({1, 0}), nullptr);
  EXPECT_EQ(cached.model({1, 0})->n_factorizations(), 1);
  cached.forget({1, 0});
  EXPECT_EQ(cached.model({1, 0}), nullptr);
}

TEST(XfemSolver, DistinctIdsFromSeveralThreads)
{
  XfemSolver solver{CrackDef{}};
  std::vector<CrackResult> results(4);
  std::vector<std::thread> threads;
  std::vector<Brazilian> set(4);
  for (unsigned i = 0; i < 4; ++i)
    threads.emplace_back(
        [&, i] {
          results[i] = solver.analyse(set[i].input(1.5e5, {i * 700, 0}));
        });
  for (auto& t : threads)
    t.join();
  for (const CrackResult& r : results)
  {
    EXPECT_EQ(r.outcome, results[0].outcome);
    EXPECT_EQ(r.history.path.size(), results[0].history.path.size());
  }
}

using rubble::testing::expect_sane;

TEST(XfemSolver, TinyAndSlenderParticlesAreStable)
{
  XfemSolver solver{CrackDef{}};
  const MaterialDef m = sandstone();
  const CrackHistory none;
  using Case = rubble::testing::LoadedShape;
  const std::vector<Case> cases = rubble::testing::tiny_slender_sliver();
  std::uint32_t id = 10;
  for (const Case& c : cases)
  {
    CrackAnalysisInput in;
    in.id = {id++, 0};
    in.shape = &c.shape;
    in.material = &m;
    in.thickness = 0.05;
    in.history = &none;
    in.loads = c.loads;
    expect_sane(solver.analyse_detailed(in));
  }
}

TEST(XfemSolver, RandomParticlesUnderRandomContactsStaySane)
{
  // 40 generator particles of 35-57 mm with 2-6 contact forces of random size and
  // direction (pushing inwards, 10-200 kN on t = 50 mm: many crack). Every analysis
  // terminates with finite stresses, a consistent outcome and conserved area.
  Random random(11);
  XfemSolver solver{CrackDef{}};
  const MaterialDef m = sandstone();
  int n_broken = 0;
  std::array<int, 3> outcomes{};
  for (std::uint32_t i = 0; i < 40; ++i)
  {
    ConvexPolygon raw =
        make_ellipse_polygon(random.integer(5, 9), random.uniform(1.0, 2.5), 0.6, random);
    const double scale = random.uniform(0.035, 0.057) / raw.equivalent_diameter();
    std::vector<Vec2> v;
    for (const Vec2& x : raw.vertices())
      v.push_back(scale * x);
    const ConvexPolygon shape = ConvexPolygon(v).centred();
    CrackHistory none;
    CrackAnalysisInput in;
    in.id = {100 + i, 0};
    in.shape = &shape;
    in.material = &m;
    in.thickness = 0.05;
    in.history = &none;
    const int n_loads = random.integer(2, 6);
    for (int k = 0; k < n_loads; ++k)
    {
      const std::size_t e =
          static_cast<std::size_t>(random.integer(0, static_cast<int>(shape.n_vertices()) - 1));
      const Vec2 p =
          shape.vertex(e) + random.uniform(0.0, 1.0) * (shape.vertex(e + 1) - shape.vertex(e));
      const Vec2 inward = -p.normalized();
      const double angle = random.uniform(-0.5, 0.5);
      const Vec2 dir(std::cos(angle) * inward.x() - std::sin(angle) * inward.y(),
                     std::sin(angle) * inward.x() + std::cos(angle) * inward.y());
      in.loads.push_back({p, random.uniform(1e4, 2e5) * dir});
    }
    const XfemAnalysisDetail d = solver.analyse_detailed(in);
    expect_sane(d);
    EXPECT_LE(d.n_growth_steps, static_cast<int>(d.elements.size()));
    if (d.result.outcome == CrackOutcome::broken)
    {
      ++n_broken;
      EXPECT_NEAR(d.result.piece_a->area() + d.result.piece_b->area(), shape.area(),
                  kSplitArea * shape.area());
    }
    if (d.result.outcome != CrackOutcome::no_crack)
    {
      EXPECT_GE(d.result.history.path.size(), 2u);
    }
    ++outcomes[static_cast<int>(d.result.outcome)];
  }
  std::printf("outcomes: %d no crack, %d stopped, %d broken\n", outcomes[0], outcomes[1],
              outcomes[2]);
  EXPECT_GT(n_broken, 0);
}

TEST(FemLineSolver, BrazilianDiskSplitsAlongBestFitLineOfFailedElements)
{
  // The failed elements (tension along the diameter, crushing under the loads) lie on the
  // vertical diameter, and so does their best-fit line, to within half an element: failed
  // elements count whole, and the 11 x 11 mesh is not symmetric about the diameter (the
  // method's mesh dependence, Fig. 11 of the paper).
  FemLineSolver solver{CrackDef{}};
  Brazilian b;
  const CrackResult r = solver.analyse(b.input(8.0e4));
  ASSERT_EQ(r.outcome, CrackOutcome::broken);
  ASSERT_EQ(r.history.path.size(), 2u);
  const double h = std::sqrt(b.disk.area() / 121.0);
  for (const Vec2& p : r.history.path)
  {
    EXPECT_LT(std::abs(p.x()), 0.5 * h);
    EXPECT_NEAR(std::abs(p.y()), 0.05, 0.05 * (1 - std::cos(M_PI / 20)) + 1e-12);
  }
  EXPECT_NEAR(r.piece_a->area() + r.piece_b->area(), b.disk.area(), kSplitArea * b.disk.area());
  EXPECT_EQ(r.n_solves, 1);
  // Below failure, and with fewer than two loads: no crack.
  EXPECT_EQ(solver.analyse(b.input(1.0e3)).outcome, CrackOutcome::no_crack);
  CrackAnalysisInput one = b.input(8.0e4);
  one.loads.resize(1);
  EXPECT_EQ(solver.analyse(one).outcome, CrackOutcome::no_crack);
}

TEST(XfemSolver, RegisteredAsXfemWithEveryElementAndMesh)
{
  BackendRegistry registry;
  register_solvers(registry);
  SceneDef scene;
  scene.crack.solver = "xfem";
  auto solver = registry.make_crack_solver(scene);
  EXPECT_EQ(solver->name(), "xfem");
  scene.crack.solver = "fem_line";
  EXPECT_EQ(registry.make_crack_solver(scene)->name(), "fem_line");
  scene.crack.solver = "xfem";
  for (MeshKind mesh : {MeshKind::structured, MeshKind::unstructured})
    for (ElementType e : {ElementType::q1, ElementType::p1, ElementType::q2, ElementType::p2})
    {
      scene.crack.mesh = mesh;
      scene.crack.element = e;
      EXPECT_EQ(registry.make_crack_solver(scene)->name(), "xfem");
    }
}

} // namespace
} // namespace rubble::fem
