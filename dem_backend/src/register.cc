#include "rubble/dem/register.h"

#include "rubble/dem/box2d_engine.h"
#include "rubble/dem/polygon_engine.h"

#include <box2d/b2_common.h>

namespace rubble::dem
{

void register_engines(BackendRegistry& registry)
{
  registry.add_dem_engine(
      "polygon",
      [](const DemDef& dem, const EffectsDef& effects, const std::vector<MaterialDef>& materials) {
        return std::make_unique<PolygonEngine>(PolygonEngineDef{dem, effects, materials});
      });
  registry.add_dem_engine(
      "box2d",
      [](const DemDef& dem, const EffectsDef& effects, const std::vector<MaterialDef>& materials) {
        return std::make_unique<Box2dEngine>(Box2dEngineDef{dem, effects, materials});
      });
}

std::string box2d_version()
{
  // The version of the Box2D package built against: the library's own b2_version still
  // says 2.4.0 in the 2.4.1 release.
  return RUBBLE_BOX2D_VERSION;
}

} // namespace rubble::dem
