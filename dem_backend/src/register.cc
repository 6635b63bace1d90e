#include "rubble/dem/register.h"

#include "rubble/dem/box2d_engine.h"
#include "rubble/dem/polygon_engine.h"

#include <box2d/b2_common.h>

namespace rubble::dem
{

void register_engines(BackendRegistry& registry)
{
  registry.add_dem_engine(
      "polygon", [](const SceneDef& scene)
      { return std::make_unique<PolygonEngine>(PolygonEngineDef::from_scene(scene)); });
  registry.add_dem_engine("box2d",
                          [](const SceneDef& scene) {
                            return std::make_unique<Box2dEngine>(Box2dEngineDef::from_scene(scene));
                          });
}

std::string box2d_version()
{
  return std::to_string(b2_version.major) + "." + std::to_string(b2_version.minor) + "." +
         std::to_string(b2_version.revision);
}

} // namespace rubble::dem
