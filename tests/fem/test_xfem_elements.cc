// Every element type (q1, p1, q2, p2) on both meshes (structured, unstructured through gmsh)
// against the same closed forms as the Q1 tests: the mesh covers the polygon exactly, patch
// tests with and without an unloaded crack on a distorted mesh, a bar uncut (E A delta / L)
// and cut through (no stiffness), the Brazilian centre stress, balanced loads giving zero
// reactions, the stability cases (tiny, slender, sliver, random particles) and the cache.
#include "fem/xfem_test_util.h"
#include "rubble/fem/unstructured_mesh.h"
#include "rubble/fem/xfem_solver.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/random.h"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

namespace rubble::fem
{
namespace
{
/// Relative tolerance of results that the discretisation reproduces exactly (linear fields,
/// free pieces): the rounding of a direct solve of <= ~1500 unknowns with stiffness
/// contrasts of ~1e2 (1e-12), and the sub-cell quadrature of cut non-affine cells (2e-11
/// measured for q1); 1e-9 leaves a margin above both.
constexpr double kExactFe = 1e-9;

/// Relative tolerance on the mesh area: straight cells between nodes on the polygon edges
/// cover it exactly, up to the rounding of a few hundred cell areas (1e-14 relative).
constexpr double kAreaTolerance = 1e-12;

/// Relative spread of the cell count about the target. Reason: the structured mesh's count
/// is a product n_s x n_t of rounded side counts (30 %); gmsh's is a step function of its
/// size parameter, because boundary edges are divided into whole segments, and full-quad
/// recombination splits each in two (a 20-gon at 120 gets 184 quadrilaterals; 50 %).
constexpr double kCellCountTolerance = 0.3;
constexpr double kUnstructuredCellCountTolerance = 0.55;

using rubble::testing::Bar;
using rubble::testing::expect_sane;
using rubble::testing::linear_field_on_boundary;
using rubble::testing::pentagon;
using rubble::testing::plane_stress;
using rubble::testing::regular;

MaterialDef rock()
{
  return rubble::testing::sandstone();
}

struct Variant
{
  ElementType element;
  MeshKind mesh;
  /// Brazilian centre stress (sx, sy) against the closed form at the default mesh (about
  /// 120 cells), relative: the tolerance reached, measured values in brazilian_tolerance().
  double brazilian;
};

std::string variant_name(const ::testing::TestParamInfo<Variant>& info)
{
  static const char* elements[] = {"q1", "p1", "q2", "p2"};
  return std::string(elements[static_cast<int>(info.param.element)]) +
         (info.param.mesh == MeshKind::structured ? "_structured" : "_unstructured");
}

class XfemElements : public ::testing::TestWithParam<Variant>
{
protected:
  CrackDef def(int target = 120) const
  {
    CrackDef d;
    d.element = GetParam().element;
    d.mesh = GetParam().mesh;
    d.target_elements = target;
    return d;
  }
};

void expect_uniform_stress(const XfemModel& model, const Eigen::Vector3d& expected)
{
  rubble::testing::expect_uniform_stress(model, expected, kExactFe);
}

TEST_P(XfemElements, MeshCoversThePolygonWithItsVerticesAsNodes)
{
  const ConvexPolygon rod({{-0.05, -0.0005}, {0.05, -0.0005}, {0.05, 0.0005}, {-0.05, 0.0005}});
  const ConvexPolygon sliver = ConvexPolygon({{0, 0}, {0.05, 0}, {0.025, 0.001}}).centred();
  for (const ConvexPolygon& shape : {pentagon(), regular(20, 0.05), rod, sliver})
  {
    XfemModel model(shape, rock(), 0.1, def());
    model.solve({});
    double area = 0.0;
    for (const ElementResult& e : model.elements())
    {
      EXPECT_GT(e.area, 0.0);
      area += e.area;
    }
    EXPECT_NEAR(area, shape.area(), kAreaTolerance * shape.area());
    for (const Vec2& v : shape.vertices())
    {
      double nearest = 1e300;
      for (std::size_t n = 0; n < model.n_vertices(); ++n)
        nearest = std::min(nearest, (model.nodes()[n] - v).norm());
      EXPECT_LT(nearest, 1e-12 * shape.length_scale()) << "polygon vertex is not a mesh node";
    }
    const double spread = GetParam().mesh == MeshKind::structured ? kCellCountTolerance
                                                                  : kUnstructuredCellCountTolerance;
    EXPECT_NEAR(static_cast<double>(model.n_cells()), 120.0, spread * 120.0);
    const bool triangles =
        GetParam().element == ElementType::p1 || GetParam().element == ElementType::p2;
    EXPECT_EQ(model.vertices_per_cell(), triangles ? 3u : 4u);
  }
}

TEST_P(XfemElements, PatchTestUncracked)
{
  const MaterialDef m = rock();
  XfemModel model(pentagon(), m, 0.1, def());
  Eigen::Matrix2d G;
  G << 1e-4, 3e-5, -1e-5, -2e-4;
  model.use_prescribed(linear_field_on_boundary(model, G));
  model.solve({});
  expect_uniform_stress(model,
                        plane_stress(m) * Eigen::Vector3d(G(0, 0), G(1, 1), G(0, 1) + G(1, 0)));
}

TEST_P(XfemElements, PatchTestWithUnloadedInteriorCrack)
{
  const MaterialDef m = rock();
  XfemModel model(pentagon(), m, 0.1, def());
  model.set_crack({{-0.23, -0.11}, {0.07, -0.11}, {0.21, -0.11}});
  ASSERT_GE(model.cut_cells().size(), 3u);
  ASSERT_FALSE(model.enriched_nodes().empty());
  const double e = 1e-4;
  Eigen::Matrix2d G;
  G << e, 0, 0, -m.poisson_ratio * e;
  model.use_prescribed(linear_field_on_boundary(model, G));
  model.solve({});
  expect_uniform_stress(model, Eigen::Vector3d(m.youngs_modulus * e, 0, 0));
  EXPECT_LT(model.crack_opening_at({0.0, -0.11}).norm(), kExactFe * e);
}

TEST_P(XfemElements, UncutBarMatchesClosedForm)
{
  const Bar bar;
  XfemModel model(bar.shape, rock(), bar.t, def(40));
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double force = rock().youngs_modulus * 0.2 * bar.t * bar.delta;
  EXPECT_NEAR(Bar::right_reaction(model), force, kExactFe * force);
}

TEST_P(XfemElements, BarCutThroughComesApart)
{
  const Bar bar;
  XfemModel model(bar.shape, rock(), bar.t, def(40));
  const std::vector<Vec2> crack{{0.53, 0.0}, {0.51, 0.2}};
  model.set_crack(crack);
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double force = rock().youngs_modulus * 0.2 * bar.t * bar.delta;
  EXPECT_LT(std::abs(Bar::right_reaction(model)), kExactFe * force);
  for (const ElementResult& e : model.elements())
    EXPECT_LT(e.stress.norm(), kExactFe * rock().youngs_modulus * bar.delta);
  EXPECT_NEAR(std::abs(model.crack_opening_at({0.52, 0.1}).x()), bar.delta, kExactFe * bar.delta);
}

TEST_P(XfemElements, BrazilianCentreStressMatchesClosedForm)
{
  const double D = 0.1, t = 0.05, P = 1.0e4;
  XfemModel model(regular(20, 0.5 * D), rock(), t, def());
  model.solve({{{0, 0.5 * D}, {0, -P}}, {{0, -0.5 * D}, {0, P}}});
  const Eigen::Vector3d s = model.stress_at({0, 0});
  const double unit = P / (M_PI * D * t);
  const double tol = GetParam().brazilian;
  EXPECT_NEAR(s.x(), 2 * unit, tol * 2 * unit);
  EXPECT_NEAR(s.y(), -6 * unit, tol * 6 * unit);
  EXPECT_LT(std::abs(s.z()), tol * 6 * unit);
  std::printf("Brazilian centre (%zu cells): sx %.4f sy %.4f of closed form\n", model.n_cells(),
              s.x() / (2 * unit), s.y() / (-6 * unit));
}

TEST_P(XfemElements, BalancedLoadsGiveZeroReactions)
{
  const double R = 0.02;
  const std::vector<PointLoad> loads{{{R, 0}, {-3e3, 1e3}},
                                     {{-R, 0}, {2e3, -0.5e3}},
                                     {{0, R}, {1.25e3, -2e3}},
                                     {{0, -R}, {-0.25e3, 1.5e3}}};
  for (SupportScheme scheme :
       {SupportScheme::inertia_relief, SupportScheme::statically_determinate})
  {
    CrackDef d = def();
    d.support = scheme;
    XfemModel model(regular(8, R, 0.0), rock(), 0.05, d);
    model.solve(loads);
    EXPECT_LT(model.reactions().force.norm(), kExactFe * 3e3);
    EXPECT_LT(std::abs(model.reactions().moment), kExactFe * 3e3 * R);
  }
}

TEST_P(XfemElements, TinySlenderSliverAndRandomParticlesAreStable)
{
  XfemSolver solver{def()};
  const MaterialDef m = rock();
  const CrackHistory none;
  using Case = rubble::testing::LoadedShape;
  std::vector<Case> cases = rubble::testing::tiny_slender_sliver();
  // Random generator particles (35-57 mm, 2-6 inward contacts of 10-200 kN on t = 50 mm).
  Random random(23);
  for (int i = 0; i < 8; ++i)
  {
    ConvexPolygon raw =
        make_ellipse_polygon(random.integer(5, 9), random.uniform(1.0, 2.5), 0.6, random);
    const double scale = random.uniform(0.035, 0.057) / raw.equivalent_diameter();
    std::vector<Vec2> v;
    for (const Vec2& x : raw.vertices())
      v.push_back(scale * x);
    Case c{ConvexPolygon(v).centred(), {}};
    const int n_loads = random.integer(2, 6);
    for (int k = 0; k < n_loads; ++k)
    {
      const std::size_t e =
          static_cast<std::size_t>(random.integer(0, static_cast<int>(c.shape.n_vertices()) - 1));
      const Vec2 p = c.shape.vertex(e) +
                     random.uniform(0.0, 1.0) * (c.shape.vertex(e + 1) - c.shape.vertex(e));
      c.loads.push_back({p, -random.uniform(1e4, 2e5) * p.normalized()});
    }
    cases.push_back(std::move(c));
  }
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
    const XfemAnalysisDetail d = solver.analyse_detailed(in);
    expect_sane(d);
    if (d.result.outcome == CrackOutcome::broken)
    {
      EXPECT_NEAR(d.result.piece_a->area() + d.result.piece_b->area(), c.shape.area(),
                  1e-12 * c.shape.area());
    }
  }
}

TEST_P(XfemElements, CachedModelIsReused)
{
  XfemSolver solver{def()};
  const ConvexPolygon disk = regular(20, 0.05);
  const MaterialDef m = rock();
  const CrackHistory none;
  CrackAnalysisInput in;
  in.id = {5, 0};
  in.shape = &disk;
  in.material = &m;
  in.thickness = 0.05;
  in.history = &none;
  in.loads = {{{0, 0.05}, {0, -1e3}}, {{0, -0.05}, {0, 1e3}}};
  ASSERT_EQ(solver.analyse(in).outcome, CrackOutcome::no_crack);
  const XfemModel* first = solver.model(in.id);
  const int n = first->n_factorizations();
  in.loads = {{{0, 0.05}, {0, -2e3}}, {{0, -0.05}, {0, 2e3}}};
  solver.analyse(in);
  EXPECT_EQ(solver.model(in.id), first);
  EXPECT_EQ(first->n_factorizations(), n);
}

TEST_P(XfemElements, AModelReleasedBetweenSolvesGivesTheSameResultsToTheBit)
{
  // The crack-model cache under a budget releases a model's setup objects, quadrature data
  // and results between analyses (XfemModel::release_setup_objects) and the next solve or
  // averaging makes them again: the results must be those of a model that kept everything,
  // bit for bit, before and after a crack changes the system.
  const double R = 0.02;
  const ConvexPolygon grain = regular(8, R, 0.2);
  const std::vector<PointLoad> first{{{R, 0}, {-3e3, 1e3}}, {{-R, 0}, {3e3, -1e3}}};
  const std::vector<PointLoad> second{{{0, R}, {1e3, -4e3}}, {{0, -R}, {-1e3, 4e3}}};
  XfemModel kept(grain, rock(), 0.05, def());
  XfemModel released(grain, rock(), 0.05, def());
  const double radius = 0.4 * R; // several cells: the averaging reads the quadrature data
  auto expect_same = [&](const char* when)
  {
    SCOPED_TRACE(when);
    ASSERT_EQ(kept.n_dofs(), released.n_dofs());
    ASSERT_EQ(kept.elements().size(), released.elements().size());
    for (std::size_t c = 0; c < kept.elements().size(); ++c)
      ASSERT_EQ(kept.elements()[c].stress, released.elements()[c].stress) << "cell " << c;
    std::vector<Eigen::Vector3d> a, b;
    kept.nonlocal_cell_stresses(radius, a);
    released.nonlocal_cell_stresses(radius, b);
    ASSERT_EQ(a, b);
    EXPECT_EQ(kept.reactions().force, released.reactions().force);
    EXPECT_EQ(kept.stress_at({0.3 * R, 0.1 * R}), released.stress_at({0.3 * R, 0.1 * R}));
  };
  kept.solve(first);
  released.solve(first);
  const std::size_t whole = released.memory_bytes();
  released.release_setup_objects();
  EXPECT_LT(released.memory_bytes(), whole) << "releasing drops part of the model";
  kept.solve(second);
  released.solve(second);
  expect_same("uncracked, after a release");
  const std::vector<Vec2> crack{{-0.9 * R, -0.2 * R}, {0.1 * R, 0.05 * R}};
  released.release_setup_objects();
  kept.set_crack(crack);
  released.set_crack(crack);
  ASSERT_FALSE(released.cut_cells().empty());
  kept.solve(second);
  released.solve(second);
  expect_same("cracked, set up again after a release");
  EXPECT_EQ(kept.crack_opening_at({-0.4 * R, -0.075 * R}),
            released.crack_opening_at({-0.4 * R, -0.075 * R}));
}

// Brazilian tolerances at the default target of 120 cells: the larger of the sx and sy
// errors measured (cells in brackets), times about 1.5. Point values at the centre: linear
// triangles have a constant stress per cell, and the centre is a node shared by cells of
// different stress, so p1 is the least accurate there.
//   q1 structured (121)  +1.2 %     q1 unstructured (184)  -2.9 %
//   p1 structured (128)  -17.6 %    p1 unstructured (92)   -17.4 %
//   q2 structured (121)  +0.7 %     q2 unstructured (184)  +1.2 %
//   p2 structured (128)  +9.1 %     p2 unstructured (92)   +4.0 %
INSTANTIATE_TEST_SUITE_P(Variants, XfemElements,
                         ::testing::Values(Variant{ElementType::q1, MeshKind::structured, 0.02},
                                           Variant{ElementType::p1, MeshKind::structured, 0.27},
                                           Variant{ElementType::q2, MeshKind::structured, 0.015},
                                           Variant{ElementType::p2, MeshKind::structured, 0.14},
                                           Variant{ElementType::q1, MeshKind::unstructured, 0.045},
                                           Variant{ElementType::p1, MeshKind::unstructured, 0.27},
                                           Variant{ElementType::q2, MeshKind::unstructured, 0.02},
                                           Variant{ElementType::p2, MeshKind::unstructured, 0.06}),
                         variant_name);

} // namespace
} // namespace rubble::fem
