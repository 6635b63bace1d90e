// Benchmark of the DEM engines on the paper's 1194-particle assembly, settled into a dense
// pile in a box under gravity (friction 0.5, local damping 0.7, Table 2 stiffness): the same
// scene on the polygon engine and on Box2D (which substitutes inelastic contacts for the
// damping and takes the same time step).
//   build/tests/benchmarks/bench_dem --benchmark_out=bench_dem.json
// BM_DensePile1194_2Threads steps the polygon engine on two threads (set_threads); its
// rates are per wall-clock second (UseRealTime). BM_DensePile5000 and its two-thread form:
// the same with 5000 grains, for the cost per particle-step against the number of grains.
// BM_CoreToCoreRoundTrip measures the machine, not the engine: what a datum shared between
// two threads costs, which sets what the second thread can give.
// Reports DEM steps per second, particle-steps per second (items_per_second) and wall time
// per simulated second.
#include "rubble/dem/box2d_engine.h"
#include "rubble/dem/polygon_engine.h"
#include "rubble/geometry/particle_generator.h"

#include <atomic>
#include <benchmark/benchmark.h>
#include <cstdint>
#include <memory>
#include <thread>

using namespace rubble;

namespace
{
template <class Engine, class EngineDef>
std::unique_ptr<DemEngine> dense_pile(int n_particles, int settle_steps, int threads = 1)
{
  EngineDef def;
  def.effects.gravity = GravityDef{};
  def.effects.friction = FrictionDef{0.5};
  def.effects.local_damping = LocalDampingDef{0.7};
  std::unique_ptr<DemEngine> engine = std::make_unique<Engine>(def);
  engine->set_threads(threads); // the polygon engine's results do not depend on it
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

void run_pile(benchmark::State& state, DemEngine& engine, int n_grains)
{
  const int batch = 100;
  for (auto _ : state)
    engine.step(batch);
  const double steps = static_cast<double>(state.iterations()) * batch;
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  // Wall seconds per simulated second: the inverse rate of simulated time.
  state.counters["wall_s_per_simulated_s"] = benchmark::Counter(
      steps * engine.time_step(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["time_step_s"] = engine.time_step();
  state.counters["contacts"] = static_cast<double>(engine.diagnostics().n_contacts);
  state.counters["coordination"] = engine.diagnostics().coordination_number;
  state.SetItemsProcessed(static_cast<std::int64_t>(steps * n_grains));
}
} // namespace

static void BM_DensePile1194(benchmark::State& state)
{
  static std::unique_ptr<DemEngine> engine =
      dense_pile<dem::PolygonEngine, dem::PolygonEngineDef>(1194, 20000);
  run_pile(state, *engine, 1194);
}
BENCHMARK(BM_DensePile1194)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same pile (bit for bit the same trajectory) stepped on two threads.
static void BM_DensePile1194_2Threads(benchmark::State& state)
{
  static std::unique_ptr<DemEngine> engine =
      dense_pile<dem::PolygonEngine, dem::PolygonEngineDef>(1194, 20000, 2);
  run_pile(state, *engine, 1194);
}
BENCHMARK(BM_DensePile1194_2Threads)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

// The same kind of pile, four times larger (5000 grains): particle-steps per second should
// stay as at 1194 if the cost is linear in the number of grains. It falls from twice the
// height: twice the settling steps give about the same coordination number.
static void BM_DensePile5000(benchmark::State& state)
{
  static std::unique_ptr<DemEngine> engine =
      dense_pile<dem::PolygonEngine, dem::PolygonEngineDef>(5000, 40000);
  run_pile(state, *engine, 5000);
}
BENCHMARK(BM_DensePile5000)->Unit(benchmark::kMillisecond)->MinTime(3.0);

static void BM_DensePile5000_2Threads(benchmark::State& state)
{
  static std::unique_ptr<DemEngine> engine =
      dense_pile<dem::PolygonEngine, dem::PolygonEngineDef>(5000, 40000, 2);
  run_pile(state, *engine, 5000);
}
BENCHMARK(BM_DensePile5000_2Threads)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

static void BM_DensePile1194_Box2d(benchmark::State& state)
{
  static std::unique_ptr<DemEngine> engine =
      dense_pile<dem::Box2dEngine, dem::Box2dEngineDef>(1194, 20000);
  run_pile(state, *engine, 1194);
}
BENCHMARK(BM_DensePile1194_Box2d)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Not the engine: the machine. Two threads hand one cache line back and forth (each waits
// for the other's store); the time per round trip is what every datum costs that one thread
// writes and the other reads in the same step, and so what the second core can give
// (docs/studies/scaling/README.md: 335-415 ns on this virtual machine in an hour when two
// threads stepped the pile barely faster than one).
static void BM_CoreToCoreRoundTrip(benchmark::State& state)
{
  alignas(64) std::atomic<std::int64_t> line{0};
  std::atomic<bool> stop{false};
  std::thread other(
      [&]
      {
        for (std::int64_t seen = 0; !stop.load(std::memory_order_relaxed);)
        {
          const std::int64_t v = line.load(std::memory_order_acquire);
          if (v > seen && v % 2 == 1)
          {
            line.store(v + 1, std::memory_order_release);
            seen = v + 1;
          }
        }
      });
  std::int64_t v = 0;
  for (auto _ : state)
  {
    line.store(++v, std::memory_order_release); // odd: the other thread's turn
    while (line.load(std::memory_order_acquire) != v + 1)
    {
    }
    ++v;
  }
  stop.store(true);
  other.join();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CoreToCoreRoundTrip)->Unit(benchmark::kNanosecond)->MinTime(1.0)->UseRealTime();

BENCHMARK_MAIN();
