# rubble_core: shared geometry, definition structs, the error type and the abstract
# interfaces (DemEngine, CrackSolver). Depends on Eigen only.
add_library(rubble_core
  src/error.cc
  src/geometry/convex_polygon.cc
  src/geometry/overlap.cc
  src/geometry/split.cc
  src/geometry/particle_generator.cc
  src/geometry/convex_hull.cc
  src/particle_set.cc
  src/backend_registry.cc
  src/dem_engine.cc
  src/crack_solver.cc
  src/pile_measures.cc
  src/breakage_measures.cc
)
target_include_directories(rubble_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rubble_core PUBLIC Eigen3::Eigen PRIVATE rubble_warnings)
add_library(rubble::core ALIAS rubble_core)

# rubble_coupling: the simulation driver and the DEM-XFEM coupler. Depends only on
# rubble_core: the interfaces, never a concrete backend.
add_library(rubble_coupling
  src/simulation.cc
  src/stage_runner.cc
  src/coupler.cc
  src/specimen.cc
)
find_package(Threads REQUIRED)
target_include_directories(rubble_coupling PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rubble_coupling PUBLIC rubble_core PRIVATE rubble_warnings Threads::Threads)
add_library(rubble::coupling ALIAS rubble_coupling)
