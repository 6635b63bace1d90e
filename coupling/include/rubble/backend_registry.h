#pragma once
/// @file
/// Backends by name. A scene names its DEM engine (`dem.engine`) and crack solver
/// (`crack.solver`); the registry turns the name into an object. Backends are registered
/// explicitly by the program that links them (see adapters/cli), so that coupling/ depends
/// on no backend and tests can register test doubles.

#include "rubble/crack_solver.h"
#include "rubble/dem_engine.h"
#include "rubble/scene_def.h"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace rubble
{

class BackendRegistry
{
public:
  using DemFactory = std::function<std::unique_ptr<DemEngine>(const SceneDef&)>;
  using CrackFactory = std::function<std::unique_ptr<CrackSolver>(const SceneDef&)>;

  void add_dem_engine(const std::string& name, DemFactory factory);
  void add_crack_solver(const std::string& name, CrackFactory factory);

  /// Builds `scene.dem.engine`. Throws rubble::Error listing the available engines.
  std::unique_ptr<DemEngine> make_dem_engine(const SceneDef& scene) const;
  /// Builds `scene.crack.solver`. Throws rubble::Error listing the available solvers.
  std::unique_ptr<CrackSolver> make_crack_solver(const SceneDef& scene) const;

  std::vector<std::string> dem_engines() const;
  std::vector<std::string> crack_solvers() const;

private:
  std::map<std::string, DemFactory> dem_;
  std::map<std::string, CrackFactory> crack_;
};

} // namespace rubble
