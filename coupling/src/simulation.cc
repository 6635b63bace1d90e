#include "rubble/simulation.h"

#include "rubble/error.h"

#include <algorithm>
#include <chrono>

namespace rubble
{

Simulation::Simulation(SceneDef scene, const BackendRegistry& registry)
    : scene_(std::move(scene)), registry_(registry)
{
}

void Simulation::check() const
{
  // The stage driver (compaction, relaxation, hydrostatic and biaxial loading) is not
  // written yet: refuse at check time rather than after building everything.
  if (needs_dem())
    throw Error("loading stages are not implemented in this version of rubble",
                "remove the [[stage]] tables to only generate the assembly", "stage");
  if (needs_crack_solver())
  {
    const auto solvers = registry_.crack_solvers();
    if (std::find(solvers.begin(), solvers.end(), scene_.crack.solver) == solvers.end())
      registry_.make_crack_solver(scene_); // throws the registry's message
  }
}

RunReport Simulation::run(const ProgressFn& progress)
{
  check();
  const auto start = std::chrono::steady_clock::now();
  RunReport report;
  if (progress)
    progress("generating particles", 0.0);
  report.particles = build_particle_set(scene_);
  for (const ConvexPolygon& p : report.particles.shapes)
    report.solid_area += p.area();
  if (progress)
    progress("generating particles", 1.0);

  // Only what the scene declares is built.
  std::unique_ptr<CrackSolver> crack;
  if (needs_crack_solver())
  {
    crack = registry_.make_crack_solver(scene_);
    report.crack_solver_built = true;
  }

  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

} // namespace rubble
