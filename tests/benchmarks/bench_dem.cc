// Benchmark of the polygon DEM engine on the paper's 1194-particle assembly, settled into a
// dense pile in a box under gravity (friction 0.5, local damping 0.7, Table 2 stiffness).
//   build/tests/benchmarks/bench_dem --benchmark_out=bench_dem.json
// Reports DEM steps per second and particle-steps per second (items_per_second).
#include "rubble/dem/polygon_engine.h"
#include "rubble/geometry/particle_generator.h"

#include <benchmark/benchmark.h>
#include <memory>

using namespace rubble;

namespace
{
std::unique_ptr<dem::PolygonEngine> dense_pile(int n_particles, int settle_steps)
{
  dem::PolygonEngineDef def;
  def.effects.gravity = GravityDef{};
  def.effects.friction = FrictionDef{0.5};
  def.effects.local_damping = LocalDampingDef{0.7};
  auto engine = std::make_unique<dem::PolygonEngine>(def);
  Random random(2026);
  const auto types = make_shape_types(ShapeDef{}, random);
  const auto d = sample_diameters({{0.035, 0.0}, {0.045, 0.4}, {0.057, 1.0}}, n_particles, random);
  PlacementDef place;
  place.solid_fraction = 0.45;
  Assembly a = generate_assembly(types, d, place, random);
  const double r = 0.5 * a.region_diameter;
  // A box around the placement circle: floor and two walls (fixed polygons).
  auto wall = [&](double x0, double y0, double x1, double y1)
  {
    engine->add_particle(
        {ConvexPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}), 0, {0, 0}, 0, true});
  };
  wall(-r - 0.2, -r - 0.2, r + 0.2, -r); // floor
  wall(-r - 0.2, -r, -r, 3 * r);         // left
  wall(r, -r, r + 0.2, 3 * r);           // right
  for (const ConvexPolygon& p : a.particles)
    engine->add_particle({p, 0, {0, 0}, 0});
  engine->step(settle_steps);
  return engine;
}
} // namespace

static void BM_DensePile1194(benchmark::State& state)
{
  static std::unique_ptr<dem::PolygonEngine> engine = dense_pile(1194, 20000);
  const int batch = 100;
  for (auto _ : state)
    engine->step(batch);
  const double steps = static_cast<double>(state.iterations()) * batch;
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["contacts"] = static_cast<double>(engine->diagnostics().n_contacts);
  state.counters["coordination"] = engine->diagnostics().coordination_number;
  state.SetItemsProcessed(static_cast<std::int64_t>(steps * 1194));
}
BENCHMARK(BM_DensePile1194)->Unit(benchmark::kMillisecond)->MinTime(3.0);

BENCHMARK_MAIN();
