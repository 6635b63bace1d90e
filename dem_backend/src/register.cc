#include "rubble/dem/register.h"

#include <box2d/b2_common.h>

namespace rubble::dem
{

void register_engines(BackendRegistry& /*registry*/)
{
  // The polygon engine and the Box2D adapter register here once they exist. Until then a
  // scene with loading stages is refused by BackendRegistry with the list of engines.
}

std::string box2d_version()
{
  return std::to_string(b2_version.major) + "." + std::to_string(b2_version.minor) + "." +
         std::to_string(b2_version.revision);
}

} // namespace rubble::dem
