// Benchmarks of the XFEM crack solver on one paper-sized particle (a 45 mm octagon, about
// 120 cells, 4 contact loads in equilibrium, below failure so that no crack starts):
//   first analysis:  mesh, DoFs, assembly, factorization, solve, safety factors;
//   re-analysis:     the same particle under changed loads (cached model, crack unchanged):
//                    right-hand side, back substitution, element stresses, safety factors.
//   build/tests/benchmarks/bench_xfem --benchmark_out=bench_xfem.json
#include "rubble/fem/xfem_solver.h"

#include <benchmark/benchmark.h>
#include <cmath>

using namespace rubble;
using namespace rubble::fem;

namespace
{
struct Particle
{
  ConvexPolygon shape = make_shape();
  MaterialDef material;
  CrackHistory history;

  static ConvexPolygon make_shape()
  {
    std::vector<Vec2> v;
    for (int i = 0; i < 8; ++i)
    {
      const double a = 0.3 + 2.0 * M_PI * i / 8;
      v.emplace_back(0.0225 * std::cos(a) * 1.2, 0.0225 * std::sin(a) / 1.2);
    }
    return ConvexPolygon(v).centred();
  }

  CrackAnalysisInput input(double scale)
  {
    CrackAnalysisInput in;
    in.id = {3, 0};
    in.shape = &shape;
    in.material = &material;
    in.thickness = 1.0;
    in.history = &history;
    const auto& v = shape.vertices();
    // Two balanced pairs through the centroid: equilibrium in force and moment.
    const Vec2 a = 0.5 * (v[0] + v[1]), b = -a, c = 0.5 * (v[2] + v[3]), d = -c;
    in.loads = {{a, -scale * 2e4 * a.normalized()},
                {b, -scale * 2e4 * b.normalized()},
                {c, -scale * 1e4 * c.normalized()},
                {d, -scale * 1e4 * d.normalized()}};
    return in;
  }
};

void BM_XfemFirstAnalysis(benchmark::State& state)
{
  Particle p;
  XfemSolver solver{CrackDef{}};
  for (auto _ : state)
  {
    solver.forget({3, 0});
    const CrackResult r = solver.analyse(p.input(1.0));
    benchmark::DoNotOptimize(r.n_solves);
    if (r.outcome != CrackOutcome::no_crack)
      state.SkipWithError("the benchmark particle cracked");
  }
  const XfemModel* m = solver.model({3, 0});
  state.counters["cells"] = static_cast<double>(m->n_cells());
  state.counters["dofs"] = static_cast<double>(m->n_dofs());
}
BENCHMARK(BM_XfemFirstAnalysis)->Unit(benchmark::kMillisecond);

void BM_XfemReanalysis(benchmark::State& state)
{
  Particle p;
  XfemSolver solver{CrackDef{}};
  solver.analyse(p.input(1.0));
  double scale = 1.0;
  for (auto _ : state)
  {
    scale = scale > 1.0 ? 0.9 : 1.1; // changed loads every time
    const CrackResult r = solver.analyse(p.input(scale));
    benchmark::DoNotOptimize(r.n_solves);
  }
  const XfemModel* m = solver.model({3, 0});
  state.counters["cells"] = static_cast<double>(m->n_cells());
  state.counters["dofs"] = static_cast<double>(m->n_dofs());
  state.counters["factorizations"] = m->n_factorizations();
}
BENCHMARK(BM_XfemReanalysis)->Unit(benchmark::kMicrosecond);

void BM_XfemModelSolveOnly(benchmark::State& state)
{
  Particle p;
  XfemModel model(p.shape, p.material, 1.0, CrackDef{});
  const CrackAnalysisInput in = p.input(1.0);
  model.solve(in.loads);
  for (auto _ : state)
  {
    model.solve(in.loads);
    benchmark::DoNotOptimize(model.elements().data());
  }
}
BENCHMARK(BM_XfemModelSolveOnly)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
