#include "rubble/fem/register.h"

#include <deal.II/base/config.h>

namespace rubble::fem
{

void register_solvers(BackendRegistry& /*registry*/)
{
  // The XFEM solver and the FEM breakage-path predictor register here once they exist.
  // Until then a scene that declares [effects.breakage] is refused with the list of solvers.
}

std::string deal_ii_version()
{
  return DEAL_II_PACKAGE_VERSION;
}

} // namespace rubble::fem
