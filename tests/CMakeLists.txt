# rubble's test suite: GoogleTest executables run by ctest. Each test pins physics or a
# contract: closed-form values, conservation, invariance, determinism, error messages.
include(GoogleTest)

# rubble_test(NAME SOURCES... [LIBS ...]): one GoogleTest executable, its tests discovered.
function(rubble_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main rubble_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "RUBBLE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(geometry)
# Test doubles of both interfaces, for the coupler's tests and the contract tests.
add_library(rubble_test_doubles doubles/fake_dem_engine.cc doubles/scripted_crack_solver.cc)
target_include_directories(rubble_test_doubles PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rubble_test_doubles PUBLIC rubble_core PRIVATE rubble_warnings)

rubble_test(test_interfaces SOURCES interfaces/test_interfaces.cc
            LIBS rubble_test_doubles rubble_coupling)
add_subdirectory(coupling)
add_subdirectory(dem)
add_subdirectory(box2d)
add_subdirectory(scene)
add_subdirectory(cli)
add_subdirectory(fem)
add_subdirectory(specimen)
add_subdirectory(paraview)
add_subdirectory(matrix)
add_subdirectory(install)
add_subdirectory(fuzz)
if(RUBBLE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(RUBBLE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
