#include "rubble/dem_engine.h"

#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"

#include <string>

namespace rubble
{

namespace
{
Error no_checkpoint(const DemEngine& e)
{
  return Error("the DEM engine '" + std::string(e.name()) + "' cannot write or read a checkpoint",
               "use dem.engine = \"polygon\" for a run with checkpoints", "checkpoint");
}
} // namespace

void DemEngine::save_state(StateWriter&) const
{
  throw no_checkpoint(*this);
}
void DemEngine::restore_state(StateReader&)
{
  throw no_checkpoint(*this);
}

void BoundaryState::measure_polygon()
{
  // Shoelace sums relative to the first vertex (so that the result does not depend on where
  // the polygon is), and the bounding box.
  Box2 box{polygon.front(), polygon.front()};
  double a2 = 0.0;
  Vec2 m = Vec2::Zero();
  const Vec2 o = polygon.front();
  for (std::size_t k = 0; k < polygon.size(); ++k)
  {
    const Vec2& p = polygon[k];
    box.lower = box.lower.cwiseMin(p);
    box.upper = box.upper.cwiseMax(p);
    const Vec2 u = p - o, w = polygon[(k + 1) % polygon.size()] - o;
    a2 += cross(u, w);
    m += cross(u, w) * (u + w);
  }
  area = 0.5 * a2;
  centre = a2 > 0.0 ? Vec2(o + m / (3.0 * a2)) : o;
  width = box.extent().x();
  height = box.extent().y();
}

} // namespace rubble
