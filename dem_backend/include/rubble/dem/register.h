#pragma once
/// @file
/// Registers the DEM engines built into rubble_dem under their scene names.

#include "rubble/backend_registry.h"

#include <string>

namespace rubble::dem
{

/// Adds every DEM engine of this library to `registry` (scene key `dem.engine`).
void register_engines(BackendRegistry& registry);

/// Version of the Box2D library linked into this build, e.g. "2.4.1".
std::string box2d_version();

} // namespace rubble::dem
