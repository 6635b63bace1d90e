// Sieve analysis, Marsal's breakage factor, sub-circle stresses and trajectories
// (rubble/breakage_measures.h): hand-computed values, invariances and a uniform stress state.
#include "rubble/breakage_measures.h"

#include <cmath>
#include <gtest/gtest.h>
#include <numeric>
#include <random>

using namespace rubble;

namespace
{
/// Percentages are sums of a handful of doubles scaled by 100 / total: 1e-12 absolute.
constexpr double kPercentTolerance = 1e-12;

/// A regular n-gon of circumradius r about `centre`.
ConvexPolygon regular(int n, double r, const Vec2& centre)
{
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k)
    v.push_back(centre + r * Vec2(std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n)));
  return ConvexPolygon(v);
}

/// The ISO 565 R20/3 set of OutputDef, m.
const std::vector<double> kSieves = OutputDef{}.sieve_sizes;
} // namespace

TEST(Sieving, NothingBrokenGivesZeroBg)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.015, 0.03);
  std::vector<ConvexPolygon> shapes;
  for (int k = 0; k < 50; ++k)
    shapes.push_back(regular(5 + k % 4, radius(rng), Vec2(0.1 * k, 0.0)));
  const std::vector<SievedGrain> g = sieved_grains(shapes);
  const SieveAnalysis a = sieve_analysis(g, g, kSieves);
  EXPECT_EQ(a.marsal_bg, 0.0);
  // A permutation of the same grains is the same sample.
  std::vector<SievedGrain> shuffled = g;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  EXPECT_NEAR(sieve_analysis(g, shuffled, kSieves).marsal_bg, 0.0, kPercentTolerance);
  EXPECT_NEAR(std::accumulate(a.retained_before.begin(), a.retained_before.end(), 0.0), 100.0,
              kPercentTolerance);
}

TEST(Sieving, HandComputedBg)
{
  // Sieves 40, 20, 10 mm (given out of order); grains as (size, mass).
  const std::vector<double> sieves{0.020, 0.040, 0.010};
  // Before: 60 on the 40 mm sieve (one of them exactly at the aperture: retained), 40 on 20.
  const std::vector<SievedGrain> before{{0.050, 30.0}, {0.040, 30.0}, {0.030, 40.0}};
  // After: a 50 mm grain became one of 15 mm (20) and one of 5 mm (10, the pan).
  const std::vector<SievedGrain> after{{0.040, 30.0}, {0.030, 40.0}, {0.015, 20.0}, {0.005, 10.0}};
  const SieveAnalysis a = sieve_analysis(before, after, sieves);
  ASSERT_EQ(a.sizes, (std::vector<double>{0.040, 0.020, 0.010}));
  const std::vector<double> rb{60, 40, 0, 0}, ra{30, 40, 20, 10};
  for (std::size_t k = 0; k < rb.size(); ++k)
  {
    EXPECT_NEAR(a.retained_before[k], rb[k], kPercentTolerance) << k;
    EXPECT_NEAR(a.retained_after[k], ra[k], kPercentTolerance) << k;
  }
  // Passing 40, 20, 10 mm.
  const std::vector<double> pb{40, 0, 0}, pa{70, 30, 10};
  for (std::size_t k = 0; k < pb.size(); ++k)
  {
    EXPECT_NEAR(a.passing_before[k], pb[k], kPercentTolerance) << k;
    EXPECT_NEAR(a.passing_after[k], pa[k], kPercentTolerance) << k;
  }
  // Decreases: 60 - 30 on the 40 mm sieve; the increases (20 + 10) are as large.
  EXPECT_NEAR(a.marsal_bg, 30.0, kPercentTolerance);
  EXPECT_NEAR(marsal_breakage_factor(a.retained_after, a.retained_before), 30.0, kPercentTolerance);
}

TEST(Sieving, BgIsInvariantUnderUniformScaling)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.003, 0.03);
  std::vector<ConvexPolygon> before, after;
  for (int k = 0; k < 80; ++k)
  {
    const double r = radius(rng);
    before.push_back(regular(6, r, Vec2(0.1 * k, 0.0)));
    // Every third grain broken into two smaller ones.
    if (k % 3 == 0)
    {
      after.push_back(regular(6, r * std::sqrt(0.3), Vec2(0.1 * k, 0.0)));
      after.push_back(regular(6, r * std::sqrt(0.7), Vec2(0.1 * k, 0.05)));
    }
    else
      after.push_back(before.back());
  }
  const double bg = sieve_analysis(sieved_grains(before), sieved_grains(after), kSieves).marsal_bg;
  ASSERT_GT(bg, 0.0);
  for (double lambda : {1e-3, 0.37, 2.5, 1e3})
  {
    auto scaled = [&](const std::vector<ConvexPolygon>& shapes)
    {
      std::vector<ConvexPolygon> out;
      for (const ConvexPolygon& p : shapes)
      {
        std::vector<Vec2> v = p.vertices();
        for (Vec2& x : v)
          x *= lambda;
        out.emplace_back(v);
      }
      return out;
    };
    std::vector<double> sieves = kSieves;
    for (double& s : sieves)
      s *= lambda;
    const double bg_scaled =
        sieve_analysis(sieved_grains(scaled(before)), sieved_grains(scaled(after)), sieves)
            .marsal_bg;
    EXPECT_NEAR(bg_scaled, bg, kPercentTolerance * 100) << "lambda " << lambda;
  }
}

TEST(SubCircles, UniformStressGivesTheSameStressInEverySubCircle)
{
  // A synthetic contact set: particles of different sizes on a disk of radius 1 m, each
  // loaded by m equilibrated contact forces f_i = -c sigma n_i at x + r n_i, which give it
  // the particle stress sigma when c = 2 A / (r m): sum (r n_i) (x) f_i = -c r (m / 2) sigma.
  const Mat2 sigma = (Mat2() << 1.5e6, 0.4e6, 0.4e6, 3.0e6).finished(); // Pa, compression +
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), size(0.02, 0.05);
  std::vector<ParticleState> states;
  std::vector<ContactLoad> loads;
  std::vector<double> areas;
  const int m = 7;
  for (std::uint32_t k = 0; states.size() < 400; ++k)
  {
    const Vec2 x(u(rng), u(rng));
    if (x.norm() > 1.0)
      continue;
    ParticleState s;
    s.id = ParticleId{k, 0};
    s.position = x;
    states.push_back(s);
    const double r = size(rng);
    const double area = 0.8 * M_PI * r * r; // any positive area
    areas.push_back(area);
    const double c = 2.0 * area / (r * m);
    for (int i = 0; i < m; ++i)
    {
      const double t = 2 * M_PI * i / m;
      const Vec2 n(std::cos(t), std::sin(t));
      loads.push_back({s.id, ParticleId{k + 1000, 0}, x + r * n, -c * (sigma * n)});
    }
  }
  std::vector<Mat2> moments;
  contact_moments(states, loads, moments);
  std::vector<Vec2> centroids;
  for (const ParticleState& s : states)
    centroids.push_back(s.position);
  const double solid_fraction = 0.8;
  const double thickness = 0.5; // m: forces act on it, so the stress is sum / (A t)
  // Moments are sums of 7 products of O(1e4 N m); relative 1e-12 of sigma.
  constexpr double kStressTolerance = 1e-12;
  for (Mat2& mo : moments)
    mo *= thickness; // the loads above are per unit thickness
  for (double f : {0.2, 0.4, 0.6, 0.8, 1.0})
  {
    int n = 0;
    const Mat2 s = sub_circle_stress(centroids, areas, moments, Vec2::Zero(), f, solid_fraction,
                                     thickness, &n);
    EXPECT_GT(n, 0);
    EXPECT_LT((s - solid_fraction * sigma).norm(), kStressTolerance * sigma.norm()) << "r " << f;
  }
  // An off-centre circle too; a circle with no centroid gives zero.
  EXPECT_LT(
      (sub_circle_stress(centroids, areas, moments, Vec2(0.5, -0.3), 0.3, 1.0, thickness) - sigma)
          .norm(),
      kStressTolerance * sigma.norm());
  int n = -1;
  EXPECT_EQ(sub_circle_stress(centroids, areas, moments, Vec2(5.0, 5.0), 0.1, 1.0, thickness, &n),
            Mat2::Zero());
  EXPECT_EQ(n, 0);
}

TEST(SubCircles, MomentsSkipLoadsOfParticlesNotListed)
{
  std::vector<ParticleState> states(2);
  states[0].id = {1, 0};
  states[1].id = {3, 0};
  states[1].position = Vec2(1.0, 0.0);
  const std::vector<ContactLoad> loads{{{0, 0}, {1, 0}, Vec2(0, 0), Vec2(1, 0)},
                                       {{1, 0}, {3, 0}, Vec2(0.5, 0), Vec2(-2, 0)},
                                       {{2, 0}, {3, 0}, Vec2(0, 0), Vec2(1, 0)},
                                       {{3, 0}, {1, 0}, Vec2(0.5, 0), Vec2(2, 0)}};
  std::vector<Mat2> moments;
  contact_moments(states, loads, moments);
  ASSERT_EQ(moments.size(), 2u);
  // Two particles pushed apart by 2 N at their midpoint: -1 N m each in xx.
  EXPECT_EQ(moments[0], (Mat2() << -1.0, 0.0, 0.0, 0.0).finished());
  EXPECT_EQ(moments[1], (Mat2() << -1.0, 0.0, 0.0, 0.0).finished());
}

TEST(Trajectories, PathsAndFates)
{
  const ParticleId a{0, 0}, b{1, 0}, c{1, 1}, d{2, 0};
  std::vector<TrajectoryFrame> frames(3);
  frames[0] = {3, 0.00, {a, b}, {Vec2(0, 0), Vec2(1, 0)}};
  frames[1] = {3, 0.01, {a, c, d}, {Vec2(0, 1), Vec2(1, 1), Vec2(2, 1)}}; // b split into c, d
  frames[2] = {3, 0.02, {a, c, d}, {Vec2(0, 2), Vec2(1, 2), Vec2(2, 2)}};
  const std::vector<Trajectory> t = trajectories(frames);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].id, a);
  EXPECT_EQ(t[0].fate, TrajectoryFate::intact);
  EXPECT_EQ(t[0].position.size(), 3u);
  EXPECT_EQ(t[0].position[2], Vec2(0, 2));
  EXPECT_EQ(t[1].id, b);
  EXPECT_EQ(t[1].fate, TrajectoryFate::broke);
  EXPECT_EQ(t[1].position.size(), 1u);
  EXPECT_EQ(t[2].id, c); // a reused slot with a new generation is a new particle
  EXPECT_EQ(t[2].fate, TrajectoryFate::fragment);
  EXPECT_EQ(t[3].fate, TrajectoryFate::fragment);
  EXPECT_EQ(t[3].axial_strain, (std::vector<double>{0.01, 0.02}));
}
