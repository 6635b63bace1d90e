#include "rubble/backend_registry.h"

#include "rubble/error.h"

namespace rubble
{
namespace
{
template <class Map>
std::vector<std::string> names_of(const Map& m)
{
  std::vector<std::string> n;
  for (const auto& [name, factory] : m)
    n.push_back(name);
  return n;
}

std::string list(const std::vector<std::string>& names)
{
  if (names.empty())
    return "none is built into this version of rubble yet";
  std::string s;
  for (const std::string& n : names)
    s += (s.empty() ? "" : ", ") + n;
  return "available: " + s;
}
} // namespace

void BackendRegistry::add_dem_engine(const std::string& name, DemFactory factory)
{
  dem_[name] = std::move(factory);
}

void BackendRegistry::add_crack_solver(const std::string& name, CrackFactory factory)
{
  crack_[name] = std::move(factory);
}

void BackendRegistry::add_dem_engine(const std::string& name, SceneDemFactory factory)
{
  dem_[name] = [f = std::move(factory)](const DemDef& dem, const EffectsDef& effects,
                                        const std::vector<MaterialDef>& materials)
  {
    SceneDef scene;
    scene.dem = dem;
    scene.effects = effects;
    scene.materials = materials;
    return f(scene);
  };
}

void BackendRegistry::add_crack_solver(const std::string& name, SceneCrackFactory factory)
{
  crack_[name] = [f = std::move(factory)](const CrackDef& crack)
  {
    SceneDef scene;
    scene.crack = crack;
    return f(scene);
  };
}

std::unique_ptr<DemEngine>
BackendRegistry::make_dem_engine(const DemDef& dem, const EffectsDef& effects,
                                 const std::vector<MaterialDef>& materials) const
{
  const auto it = dem_.find(dem.engine);
  if (it == dem_.end())
    throw Error("the DEM engine '" + dem.engine + "' is not available (" + list(dem_engines()) +
                    ")",
                "choose another engine with dem.engine, or remove the loading stages to only "
                "generate the assembly",
                "dem.engine");
  return it->second(dem, effects, materials);
}

std::unique_ptr<CrackSolver> BackendRegistry::make_crack_solver(const CrackDef& crack) const
{
  const auto it = crack_.find(crack.solver);
  if (it == crack_.end())
    throw Error(
        "the crack solver '" + crack.solver + "' is not available (" + list(crack_solvers()) + ")",
        "choose another solver with crack.solver, or leave [effects.breakage] out", "crack.solver");
  return it->second(crack);
}

std::unique_ptr<DemEngine> BackendRegistry::make_dem_engine(const SceneDef& scene) const
{
  return make_dem_engine(scene.dem, scene.effects, scene.materials);
}

std::unique_ptr<CrackSolver> BackendRegistry::make_crack_solver(const SceneDef& scene) const
{
  return make_crack_solver(scene.crack);
}

std::vector<std::string> BackendRegistry::dem_engines() const
{
  return names_of(dem_);
}
std::vector<std::string> BackendRegistry::crack_solvers() const
{
  return names_of(crack_);
}

} // namespace rubble
