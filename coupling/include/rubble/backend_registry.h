#pragma once
/// @file
/// Backends by name. A scene names its DEM engine (`dem.engine`) and crack solver
/// (`crack.solver`); the registry turns the name into an object. Backends are registered
/// explicitly by the program that links them (see adapters/cli), so that coupling/ depends
/// on no backend and tests can register test doubles.
///
/// A crack solver is built from a CrackDef alone and a DEM engine from a DemDef, the effects
/// and the materials, so that a program can use one backend without describing a whole
/// scene (examples/library). The SceneDef overloads build the scene's backends.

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
  using DemFactory = std::function<std::unique_ptr<DemEngine>(const DemDef&, const EffectsDef&,
                                                              const std::vector<MaterialDef>&)>;
  using CrackFactory = std::function<std::unique_ptr<CrackSolver>(const CrackDef&)>;
  /// Factories that read a whole scene (test doubles); they are given a default SceneDef
  /// holding the definitions asked for.
  using SceneDemFactory = std::function<std::unique_ptr<DemEngine>(const SceneDef&)>;
  using SceneCrackFactory = std::function<std::unique_ptr<CrackSolver>(const SceneDef&)>;

  void add_dem_engine(const std::string& name, DemFactory factory);
  void add_crack_solver(const std::string& name, CrackFactory factory);
  void add_dem_engine(const std::string& name, SceneDemFactory factory);
  void add_crack_solver(const std::string& name, SceneCrackFactory factory);

  /// Builds the engine `dem.engine`. Throws rubble::Error listing the available engines.
  std::unique_ptr<DemEngine> make_dem_engine(const DemDef& dem, const EffectsDef& effects,
                                             const std::vector<MaterialDef>& materials) const;
  /// Builds the solver `crack.solver`. Throws rubble::Error listing the available solvers.
  std::unique_ptr<CrackSolver> make_crack_solver(const CrackDef& crack) const;

  /// Builds `scene.dem.engine` from the scene's DEM, effects and materials.
  std::unique_ptr<DemEngine> make_dem_engine(const SceneDef& scene) const;
  /// Builds `scene.crack.solver` from `scene.crack`.
  std::unique_ptr<CrackSolver> make_crack_solver(const SceneDef& scene) const;

  std::vector<std::string> dem_engines() const;
  std::vector<std::string> crack_solvers() const;

private:
  std::map<std::string, DemFactory> dem_;
  std::map<std::string, CrackFactory> crack_;
};

} // namespace rubble
