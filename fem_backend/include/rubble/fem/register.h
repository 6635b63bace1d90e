#pragma once
/// @file
/// Registers the crack solvers built into rubble_fem under their scene names.

#include "rubble/backend_registry.h"

#include <string>

namespace rubble::fem
{

/// Adds every crack solver of this library to `registry` (scene key `crack.solver`).
void register_solvers(BackendRegistry& registry);

/// Version of the deal.II library linked into this build, e.g. "9.4.1".
std::string deal_ii_version();

} // namespace rubble::fem
