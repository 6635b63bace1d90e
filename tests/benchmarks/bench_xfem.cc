// Benchmarks of the XFEM crack solver on one paper-sized particle (a 45 mm octagon, about
// 120 cells, 4 contact loads in equilibrium, below failure so that no crack starts):
//   first analysis:  mesh, DoFs, assembly, factorization, solve, safety factors;
//   re-analysis:     the same particle under changed loads (cached model, crack unchanged;
//                    model_kB: what the cached model counts against crack.cache_mb):
//                    right-hand side, back substitution, element stresses, safety factors;
//   nonlocal stresses: a solve and the critical-distance stress of every cell, with the model
//                    as built (/0) or released between analyses (/1, as cached under a
//                    budget: its quadrature data made again).
//   build/tests/benchmarks/bench_xfem --benchmark_out=bench_xfem.json
//
// Accuracy against time (Brazilian/<element>/<mesh>/<support>/<target cells>, the study of
// scripts/study-xfem-accuracy): the uncracked Brazilian disk of §3.4 (20-gon, D = 100 mm,
// t = 50 mm, sandstone, point loads P on the vertical diameter). The timed loop is one first
// analysis (mesh, DoFs, assembly, factorization, solve); the counters are
//   sx_error, sy_error  centre stress against 2P/(pi D t) and -6P/(pi D t), relative;
//   first_crack_load_N  the load P at which the first element reaches SF = 1 (Eq. 14-15);
//   centre_failure_load_N  the same for the closed-form centre stress (what a crack that
//                       starts at the centre would need; the point loads make the elements
//                       under them fail first, at a load that falls with the mesh size);
//   cells, dofs.
//   build/tests/benchmarks/bench_xfem --benchmark_filter=Brazilian --benchmark_out=...
#include "rubble/fem/critical_distance.h"
#include "rubble/fem/hoek_brown.h"
#include "rubble/fem/xfem_solver.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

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
  // What the cached model costs the crack.cache_mb budget (XfemModel::memory_bytes).
  state.counters["model_kB"] = static_cast<double>(m->memory_bytes()) / 1024.0;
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

// The critical-distance stresses of every cell after a solve, the work of an analysis in
// which some cell's average fails (range 0: the model as built; range 1: released between
// analyses, as the cache keeps it under a budget, so that the standard quadrature data are
// made again first: the price of not keeping them).
void BM_XfemNonlocalStresses(benchmark::State& state)
{
  Particle p;
  XfemModel model(p.shape, p.material, 1.0, CrackDef{});
  const CrackAnalysisInput in = p.input(1.0);
  const double radius = averaging_radius(p.material);
  std::vector<Eigen::Vector3d> out;
  for (auto _ : state)
  {
    if (state.range(0) == 1)
      model.release_setup_objects();
    model.solve(in.loads);
    model.nonlocal_cell_stresses(radius, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["model_kB"] = static_cast<double>(model.memory_bytes()) / 1024.0;
}
BENCHMARK(BM_XfemNonlocalStresses)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// --- accuracy against time --------------------------------------------------------------

ConvexPolygon brazilian_disk(double D)
{
  std::vector<Vec2> v;
  for (int i = 0; i < 20; ++i)
  {
    const double a = 0.5 * M_PI + 2.0 * M_PI * i / 20;
    v.emplace_back(0.5 * D * std::cos(a), 0.5 * D * std::sin(a));
  }
  return ConvexPolygon(v);
}

MaterialDef sandstone()
{
  MaterialDef m;
  m.youngs_modulus = 20.0e9;
  m.poisson_ratio = 0.24;
  m.ucs = 105.3e6;
  m.hoek_brown_mi = 13.0;
  return m;
}

/// Smallest load (N) at which `min_sf(P)` < 1, by bisection on log P. Reason for the bounds
/// and steps: 1 N to 1e9 N brackets any rock disk of this size; 60 halvings of the log range
/// resolve P to 1e-15 relative, far below the discretisation error.
template <class F>
double load_at_failure(F min_sf)
{
  double lo = 0.0, hi = std::log(1e9);
  if (!(min_sf(std::exp(hi)) < 1.0))
    return std::nan("");
  for (int i = 0; i < 60; ++i)
  {
    const double mid = 0.5 * (lo + hi);
    (min_sf(std::exp(mid)) < 1.0 ? hi : lo) = mid;
  }
  return std::exp(hi);
}

void BM_Brazilian(benchmark::State& state, ElementType element, MeshKind mesh,
                  SupportScheme support)
{
  const double D = 0.1, t = 0.05, P = 1.0e4;
  const ConvexPolygon disk = brazilian_disk(D);
  const MaterialDef m = sandstone();
  CrackDef def;
  def.element = element;
  def.mesh = mesh;
  def.support = support;
  def.target_elements = static_cast<int>(state.range(0));
  const std::vector<PointLoad> loads{{{0, 0.5 * D}, {0, -P}}, {{0, -0.5 * D}, {0, P}}};
  std::unique_ptr<XfemModel> model;
  for (auto _ : state)
  {
    model = std::make_unique<XfemModel>(disk, m, t, def);
    model->solve(loads);
    benchmark::DoNotOptimize(model->elements().data());
  }
  const Eigen::Vector3d s = model->stress_at({0, 0});
  const double unit = P / (M_PI * D * t);
  const HoekBrown& hb = model->hoek_brown();
  const auto& el = model->elements();
  const double first = load_at_failure(
      [&](double load)
      {
        double sf = std::numeric_limits<double>::infinity();
        for (const ElementResult& e : el)
        {
          const Eigen::Vector3d x = e.stress * (load / P);
          sf = std::min(sf, safety_factor(hb, principal_compression(x[0], x[1], x[2])).value);
        }
        return sf;
      });
  const double centre = load_at_failure(
      [&](double load)
      {
        const double u = load / (M_PI * D * t);
        return safety_factor(hb, principal_compression(2 * u, -6 * u, 0.0)).value;
      });
  state.counters["sx_error"] = s.x() / (2 * unit) - 1.0;
  state.counters["sy_error"] = s.y() / (-6 * unit) - 1.0;
  state.counters["first_crack_load_N"] = first;
  state.counters["centre_failure_load_N"] = centre;
  state.counters["cells"] = static_cast<double>(model->n_cells());
  state.counters["dofs"] = static_cast<double>(model->n_dofs());
}

void register_accuracy_study()
{
  const std::pair<const char*, ElementType> elements[] = {{"q1", ElementType::q1},
                                                          {"q2", ElementType::q2},
                                                          {"p1", ElementType::p1},
                                                          {"p2", ElementType::p2}};
  const std::pair<const char*, MeshKind> meshes[] = {{"structured", MeshKind::structured},
                                                     {"unstructured", MeshKind::unstructured}};
  const std::pair<const char*, SupportScheme> supports[] = {
      {"inertia_relief", SupportScheme::inertia_relief},
      {"statically_determinate", SupportScheme::statically_determinate}};
  for (const auto& [en, e] : elements)
    for (const auto& [mn, mk] : meshes)
      for (const auto& [sn, sc] : supports)
      {
        const std::string name = std::string("Brazilian/") + en + "/" + mn + "/" + sn;
        auto* b = benchmark::RegisterBenchmark(name.c_str(), BM_Brazilian, e, mk, sc);
        for (int n : {30, 60, 120, 250, 500, 1000})
          b->Arg(n);
        b->Unit(benchmark::kMillisecond)->MinTime(0.1);
      }
}

} // namespace

int main(int argc, char** argv)
{
  register_accuracy_study();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
