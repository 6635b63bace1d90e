// Benchmarks of the shared geometry: the overlap of two particles (the DEM's inner loop),
// a split (a breakage event), and generating the paper's 1194-particle assembly.
//   build/tests/benchmarks/bench_geometry --benchmark_out=bench_geometry.json
#include "rubble/geometry/overlap.h"
#include "rubble/geometry/particle_generator.h"
#include "rubble/geometry/split.h"

#include <benchmark/benchmark.h>

using namespace rubble;

namespace
{
/// Pairs of 5- to 8-gons of about 45 mm with small overlaps, as in a dense assembly.
std::vector<std::pair<ConvexPolygon, ConvexPolygon>> contact_pairs(int n)
{
  Random random(7);
  std::vector<std::pair<ConvexPolygon, ConvexPolygon>> pairs;
  for (int i = 0; i < n; ++i)
  {
    auto make = [&](Vec2 at)
    {
      ConvexPolygon p =
          make_ellipse_polygon(random.integer(5, 8), random.uniform(1.0, 1.6), 0.6, random);
      const double s = 0.045 / p.equivalent_diameter();
      std::vector<Vec2> v;
      for (const Vec2& x : p.vertices())
        v.push_back(s * (x - p.centroid()));
      return ConvexPolygon(v).transformed({random.uniform(0, 6.28), at});
    };
    const ConvexPolygon a = make({0, 0});
    ConvexPolygon b = make({0.05, 0});
    // Move b towards a until they overlap slightly.
    Overlap o;
    for (double x = 0.05; x > 0.0; x -= 0.0005)
    {
      b = b.transformed({0.0, {-0.0005, 0.0}});
      intersect(a, b, o);
      if (o.area > 2e-6)
        break;
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}
} // namespace

static void BM_OverlapOfTwoParticles(benchmark::State& state)
{
  const auto pairs = contact_pairs(256);
  Overlap o;
  std::size_t i = 0;
  for (auto _ : state)
  {
    const auto& [a, b] = pairs[i++ % pairs.size()];
    intersect(a, b, o);
    benchmark::DoNotOptimize(o.area);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OverlapOfTwoParticles);

static void BM_SplitParticle(benchmark::State& state)
{
  const auto pairs = contact_pairs(64);
  std::size_t i = 0;
  for (auto _ : state)
  {
    const ConvexPolygon& p = pairs[i++ % pairs.size()].first;
    SplitResult r = split(p, p.centroid(), p.centroid() + Vec2(0.3, 1.0));
    benchmark::DoNotOptimize(r.smaller_area_fraction);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SplitParticle);

static void BM_GenerateAssembly1194(benchmark::State& state)
{
  const std::vector<GradingPoint> grading{{0.035, 0.0}, {0.045, 0.4}, {0.057, 1.0}};
  for (auto _ : state)
  {
    Random random(1);
    const auto types = make_shape_types(ShapeDef{}, random);
    const auto d = sample_diameters(grading, 1194, random);
    Assembly a = generate_assembly(types, d, PlacementDef{}, random);
    benchmark::DoNotOptimize(a.particles.data());
  }
}
BENCHMARK(BM_GenerateAssembly1194)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
