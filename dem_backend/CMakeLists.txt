# rubble_dem: the DEM engines behind rubble::DemEngine. Must not depend on deal.II.
#   polygon/  rubble's own overlap-area polygon engine (issue: polygon DEM engine)
#   box2d/    the Box2D 2.4 adapter, for cross-checks (issue: Box2D backend)
add_library(rubble_dem
  src/register.cc
  src/polygon/polygon_engine.cc
  src/box2d/box2d_engine.cc
)
target_include_directories(rubble_dem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rubble_dem PUBLIC rubble_core PRIVATE box2d::box2d rubble_warnings)
target_compile_definitions(rubble_dem PRIVATE RUBBLE_BOX2D_VERSION="${box2d_VERSION}")
add_library(rubble::dem ALIAS rubble_dem)
