#include "rubble/fem/register.h"

#include "rubble/fem/fem_line_solver.h"
#include "rubble/fem/xfem_solver.h"

#include <deal.II/base/config.h>

namespace rubble::fem
{

void register_solvers(BackendRegistry& registry)
{
  registry.add_crack_solver("xfem", [](const CrackDef& crack)
                            { return std::make_unique<XfemSolver>(crack); });
  registry.add_crack_solver("fem_line", [](const CrackDef& crack)
                            { return std::make_unique<FemLineSolver>(crack); });
}

std::string deal_ii_version()
{
  return DEAL_II_PACKAGE_VERSION;
}

} // namespace rubble::fem
