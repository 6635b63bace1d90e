#include "rubble/fem/register.h"

#include "rubble/fem/fem_line_solver.h"
#include "rubble/fem/xfem_solver.h"

#include <deal.II/base/config.h>

namespace rubble::fem
{

void register_solvers(BackendRegistry& registry)
{
  registry.add_crack_solver("xfem", [](const SceneDef& scene)
                            { return std::make_unique<XfemSolver>(scene.crack); });
  registry.add_crack_solver("fem_line", [](const SceneDef& scene)
                            { return std::make_unique<FemLineSolver>(scene.crack); });
}

std::string deal_ii_version()
{
  return DEAL_II_PACKAGE_VERSION;
}

} // namespace rubble::fem
