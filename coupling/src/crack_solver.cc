#include "rubble/crack_solver.h"

#include "rubble/error.h"

#include <string>

namespace rubble
{

CrackFields CrackSolver::fields(const CrackAnalysisInput& /*input*/,
                                const std::vector<Vec2>& /*probes*/)
{
  throw Error("the crack solver '" + std::string(name()) + "' does not report its fields",
              "use crack.solver = \"xfem\" or \"fem_line\" for specimen tests", "crack.solver");
}

} // namespace rubble
