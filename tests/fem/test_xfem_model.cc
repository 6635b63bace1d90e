// XfemModel against closed forms: patch tests (with and without an unloaded crack), a bar
// in tension (uncut: E A delta / L; cut through: no stiffness), the crack closing at its
// tip, the Brazilian disk's centre stress, reactions of balanced loads, and the numerical
// stability cases (crack through nodes, along edges, next to a node, to a vertex).
#include "fem/xfem_test_util.h"
#include "rubble/error.h"
#include "rubble/fem/xfem_solver.h"
#include "rubble/geometry/split.h"

#include <cmath>
#include <gtest/gtest.h>

namespace rubble::fem
{
namespace
{
/// Relative tolerance of results that the discretisation reproduces exactly (linear
/// displacement fields, free pieces): only the rounding of a direct solve of ~300 unknowns
/// with stiffness contrasts of ~1e2 remains, 1e-9 leaves three orders of margin above it.
constexpr double kExactFe = 1e-9;

using rubble::testing::Bar;
using rubble::testing::linear_field_on_boundary;
using rubble::testing::pentagon;
using rubble::testing::plane_stress;
using rubble::testing::regular;

MaterialDef rock()
{
  return rubble::testing::sandstone();
}

void expect_uniform_stress(const XfemModel& model, const Eigen::Vector3d& expected)
{
  rubble::testing::expect_uniform_stress(model, expected, kExactFe);
}

TEST(XfemModel, PatchTestUncracked)
{
  const MaterialDef m = rock();
  XfemModel model(pentagon(), m, 0.1, CrackDef{});
  Eigen::Matrix2d G;
  G << 1e-4, 3e-5, -1e-5, -2e-4;
  model.use_prescribed(linear_field_on_boundary(model, G));
  model.solve({});
  const Eigen::Vector3d strain(G(0, 0), G(1, 1), G(0, 1) + G(1, 0));
  expect_uniform_stress(model, plane_stress(m) * strain);
}

TEST(XfemModel, PatchTestWithUnloadedInteriorCrack)
{
  // Uniaxial stress along x and a crack along x: the crack faces carry no traction, so the
  // exact solution is still the uniform field, with zero enriched DoFs. The crack is a
  // polyline with a (straight) extra point, and its ends are inside cells (extended).
  const MaterialDef m = rock();
  XfemModel model(pentagon(), m, 0.1, CrackDef{});
  model.set_crack({{-0.23, -0.11}, {0.07, -0.11}, {0.21, -0.11}});
  ASSERT_GE(model.cut_cells().size(), 5u);
  ASSERT_FALSE(model.enriched_nodes().empty());
  const double e = 1e-4;
  Eigen::Matrix2d G;
  G << e, 0, 0, -m.poisson_ratio * e;
  model.use_prescribed(linear_field_on_boundary(model, G));
  model.solve({});
  expect_uniform_stress(model, Eigen::Vector3d(m.youngs_modulus * e, 0, 0));
  // The crack does not open.
  EXPECT_LT(model.crack_opening_at({0.0, -0.11}).norm(), kExactFe * e);
}

TEST(XfemModel, UncutBarMatchesClosedForm)
{
  const Bar bar;
  CrackDef def;
  def.target_elements = 40;
  XfemModel model(bar.shape, rock(), bar.t, def);
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double EA_over_L = rock().youngs_modulus * 0.2 * bar.t / 1.0;
  EXPECT_NEAR(Bar::right_reaction(model), EA_over_L * bar.delta, kExactFe * EA_over_L * bar.delta);
  for (const ElementResult& e : model.elements())
    EXPECT_NEAR(e.stress.x(), rock().youngs_modulus * bar.delta, kExactFe * 2e6);
}

void expect_cut_bar_comes_apart(const std::vector<Vec2>& crack, int target = 40)
{
  const Bar bar;
  CrackDef def;
  def.target_elements = target;
  XfemModel model(bar.shape, rock(), bar.t, def);
  model.set_crack(crack);
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double reference = rock().youngs_modulus * 0.2 * bar.t * bar.delta;
  EXPECT_LT(std::abs(Bar::right_reaction(model)), kExactFe * reference);
  for (const ElementResult& e : model.elements())
  {
    EXPECT_TRUE(std::isfinite(e.stress.norm()));
    EXPECT_LT(e.stress.norm(), kExactFe * rock().youngs_modulus * bar.delta);
  }
  EXPECT_NEAR(std::abs(model.crack_opening_at(0.5 * (crack.front() + crack.back())).x()), bar.delta,
              kExactFe * bar.delta);
}

TEST(XfemModel, BarCutThroughComesApart)
{
  expect_cut_bar_comes_apart({{0.53, 0.0}, {0.51, 0.2}});
}

// Target 80 gives 20 x 4 cells of 0.05 m: x = 0.5 and y = 0.1 are mesh lines.
constexpr int kSquareCells = 80;

TEST(XfemModel, BarCutAlongElementEdgesComesApart)
{
  expect_cut_bar_comes_apart({{0.5, 0.0}, {0.5, 0.2}}, kSquareCells);
}

TEST(XfemModel, BarCutThroughNodesComesApart)
{
  // The crack runs along cell diagonals, through the nodes (0.45, 0.05), (0.5, 0.1), ...
  expect_cut_bar_comes_apart({{0.4, 0.0}, {0.5, 0.1}, {0.6, 0.2}}, kSquareCells);
}

TEST(XfemModel, CrackOpeningVanishesAtTip)
{
  const Bar bar;
  CrackDef def;
  def.target_elements = 160; // 27 x 6 cells: y = 0.1 is a mesh line
  XfemModel model(bar.shape, rock(), bar.t, def);
  // Edge crack from the bottom to the cell edge at y = 0.1 (the tip), at x = 0.51.
  model.set_crack({{0.51, 0.0}, {0.51, 0.1}});
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double mouth = std::abs(model.crack_opening_at({0.51, 1e-6}).x());
  EXPECT_GT(mouth, 0.0);
  EXPECT_LT(std::abs(model.crack_opening_at({0.51, 0.1}).x()), kExactFe * mouth);
  // Monotonic closing towards the tip.
  double previous = mouth;
  for (double y : {0.02, 0.04, 0.06, 0.08, 0.099})
  {
    const double w = std::abs(model.crack_opening_at({0.51, y}).x());
    EXPECT_LE(w, previous * (1 + kExactFe));
    previous = w;
  }
}

/// Brazilian disk, 20-gon of D = 100 mm, t = 50 mm, P = 10 kN on the vertical diameter.
/// Closed form at the centre (tension positive): sx = 2P/(pi D t), sy = -6P/(pi D t).
/// Tolerance at the default mesh (121 cells): the 20-gon is not a circle and the loads are
/// point loads on a coarse mesh; measured 3.3 % on sx and 1.9 % on sy; 5 % pins it.
constexpr double kBrazilianTolerance = 0.05;

TEST(XfemModel, BrazilianCentreStressMatchesClosedForm)
{
  const double D = 0.1, t = 0.05, P = 1.0e4;
  XfemModel model(regular(20, 0.5 * D), rock(), t, CrackDef{});
  model.solve({{{0, 0.5 * D}, {0, -P}}, {{0, -0.5 * D}, {0, P}}});
  const Eigen::Vector3d s = model.stress_at({0, 0});
  const double unit = P / (M_PI * D * t);
  EXPECT_NEAR(s.x(), 2 * unit, kBrazilianTolerance * 2 * unit);
  EXPECT_NEAR(s.y(), -6 * unit, kBrazilianTolerance * 6 * unit);
  EXPECT_LT(std::abs(s.z()), kBrazilianTolerance * unit);
  std::printf("Brazilian centre: sx %.4f sy %.4f of closed form\n", s.x() / (2 * unit),
              s.y() / (-6 * unit));
}

TEST(XfemModel, TheAveragesThatCannotFailAreTheOnlyOnesSkipped)
{
  // A Brazilian disk loaded to 1.5 times the load that fails its centre in tension: some
  // averages fail (centre, under the jaws), the sides hold. The filtered call must give every
  // cell that can fail exactly the full call's average, and must never skip one whose full
  // average fails (the convex inner set of Hoek-Brown's admissible stresses). At a radius
  // below the quadrature points (the element rule) nothing may be skipped.
  const double D = 0.1, t = 0.05;
  XfemModel model(regular(20, 0.5 * D), rock(), t, CrackDef{});
  const HoekBrown& hb = model.hoek_brown();
  const double P = 1.5 * hb.tensile_strength() * M_PI * D * t / 2.0;
  model.solve({{{0, 0.5 * D}, {0, -P}}, {{0, -0.5 * D}, {0, P}}});
  for (const double radius : {0.15 * D, 1e-6 * D})
  {
    std::vector<Eigen::Vector3d> full, filtered;
    std::vector<unsigned char> can_fail;
    model.nonlocal_cell_stresses(radius, full);
    model.nonlocal_cell_stresses(radius, hb, filtered, can_fail);
    ASSERT_EQ(can_fail.size(), full.size());
    std::size_t failing = 0, skipped = 0;
    for (std::size_t c = 0; c < full.size(); ++c)
    {
      const bool fails =
          safety_factor(hb, principal_compression(full[c][0], full[c][1], full[c][2])).value < 1.0;
      failing += fails ? 1 : 0;
      if (!can_fail[c])
      {
        ++skipped;
        EXPECT_FALSE(fails) << "cell " << c << " at radius " << radius;
      }
      else
        EXPECT_EQ(filtered[c], full[c]) << "cell " << c << " at radius " << radius;
    }
    EXPECT_GT(failing, 0u) << "the load fails no average: the test would prove nothing";
    EXPECT_LT(failing, full.size());
    if (radius > 1e-3 * D)
      EXPECT_GT(skipped, 0u) << "nothing skipped: the filter saves nothing";
    else
      EXPECT_EQ(skipped, 0u) << "a radius below the points must leave every cell's own stress";
  }
}

std::vector<PointLoad> balanced_four_loads(double R)
{
  // Four contact forces in equilibrium (force and moment), not symmetric.
  return {{{R, 0}, {-3e3, 1e3}},
          {{-R, 0}, {2e3, -0.5e3}},
          {{0, R}, {1.25e3, -2e3}},
          {{0, -R}, {-0.25e3, 1.5e3}}};
}

TEST(XfemModel, BalancedLoadsGiveZeroReactions)
{
  const double R = 0.02;
  std::vector<PointLoad> loads = balanced_four_loads(R);
  Vec2 F(0, 0);
  double M = 0;
  for (const auto& l : loads)
  {
    F += l.force;
    M += cross(l.point, l.force);
  }
  ASSERT_LT(F.norm(), 1e-9);
  ASSERT_LT(std::abs(M), 1e-9);
  for (SupportScheme scheme :
       {SupportScheme::inertia_relief, SupportScheme::statically_determinate})
  {
    CrackDef def;
    def.support = scheme;
    XfemModel model(regular(8, R, 0.0), rock(), 0.05, def);
    model.solve(loads);
    EXPECT_LT(model.reactions().force.norm(), kExactFe * 3e3);
    EXPECT_LT(std::abs(model.reactions().moment), kExactFe * 3e3 * R);
    // The two schemes agree: same stress field.
    static Eigen::Vector3d first;
    if (scheme == SupportScheme::inertia_relief)
      first = model.stress_at({0.003, 0.001});
    else
      EXPECT_LT((model.stress_at({0.003, 0.001}) - first).norm(), 1e-7 * first.norm());
  }
}

TEST(XfemModel, InertiaReliefBalancesAnyLoad)
{
  // One unbalanced force: the inertia body force takes it, the supports carry nothing.
  XfemModel model(regular(8, 0.02, 0.0), rock(), 0.05, CrackDef{});
  model.solve({{{0.02, 0}, {-1e3, 2e2}}, {{0, 0.02}, {3e2, 0}}});
  EXPECT_LT(model.reactions().force.norm(), kExactFe * 1e3);
  EXPECT_LT(std::abs(model.reactions().moment), kExactFe * 1e3 * 0.02);
}

TEST(XfemModel, ReanalysisReusesFactorization)
{
  XfemModel model(regular(8, 0.02, 0.0), rock(), 0.05, CrackDef{});
  model.solve(balanced_four_loads(0.02));
  const int n = model.n_factorizations();
  std::vector<PointLoad> other = balanced_four_loads(0.02);
  for (auto& l : other)
    l.force *= 2.0;
  const Eigen::Vector3d s1 = model.stress_at({0.001, 0.002});
  model.solve(other);
  EXPECT_EQ(model.n_factorizations(), n);
  EXPECT_LT((model.stress_at({0.001, 0.002}) - 2.0 * s1).norm(), kExactFe * s1.norm());
}

TEST(XfemModel, TinyEnrichmentSupportIsRemoved)
{
  // A crack passing 1e-7 element sizes beside a row of nodes: the nodes on the far side
  // would have an enrichment living on a sliver of their support.
  const Bar bar;
  CrackDef def;
  def.target_elements = kSquareCells;
  XfemModel model(bar.shape, rock(), bar.t, def);
  const double eps = 1e-7 * 0.05;
  model.set_crack({{0.5 + eps, 0.0}, {0.5 + eps, 0.2}});
  EXPECT_GT(model.n_enrichments_removed(), 0);
  model.use_prescribed(bar.ends(model));
  model.solve({});
  const double reference = rock().youngs_modulus * 0.2 * bar.t * bar.delta;
  // Still cut through, nothing singular or NaN. Without the dropped enrichment the sliver on
  // the far side of the nodes (1e-7 of a cell) still ties the pieces, with a stiffness of
  // that order per cell: 100 x 1e-7 of the uncut bar's force bounds it.
  EXPECT_LT(std::abs(Bar::right_reaction(model)), 1e-5 * reference);
  for (const ElementResult& e : model.elements())
    EXPECT_TRUE(std::isfinite(e.stress.norm()));
}

TEST(XfemModel, CrackToPolygonVertexSplits)
{
  // A square cut from the middle of its bottom edge to its top-right vertex.
  const ConvexPolygon square({{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}});
  XfemModel model(square, rock(), 0.1, CrackDef{});
  model.set_crack({{0.0, -0.5}, {0.5, 0.5}});
  EXPECT_TRUE(model.on_boundary(model.crack_path().back()));
  model.solve({{{-0.5, 0.0}, {-1e3, 0}}, {{0.5, -0.3}, {1e3, 0}}});
  for (const ElementResult& e : model.elements())
    EXPECT_TRUE(std::isfinite(e.stress.norm()));
  const SplitResult pieces = split(square, model.crack_path().front(), model.crack_path().back());
  ASSERT_EQ(pieces.status, SplitStatus::split);
  EXPECT_NEAR(pieces.left->area() + pieces.right->area(), 1.0, 1e-12);
}

} // namespace
} // namespace rubble::fem
