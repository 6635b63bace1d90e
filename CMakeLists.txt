cmake_minimum_required(VERSION 3.22)
project(rubble VERSION 0.1.0 DESCRIPTION "DEM-XFEM breakage of angular rock particles in 2D"
        LANGUAGES C CXX)

# rubble: a coupling library (coupling/) with pluggable DEM backends (dem_backend/), an XFEM
# crack-solver backend (fem_backend/), file formats and the command line (adapters/).
# All dependencies are Debian packages (scripts/install-deps).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RUBBLE_BUILD_TESTS "Build the test suite" ON)
option(RUBBLE_BUILD_BENCHMARKS "Build the benchmarks" ON)
# ASan + UBSan on every target (CI's sanitizer stage, scripts/sanitize; use its own build folder).
option(RUBBLE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(RUBBLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
find_package(box2d 2.4 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

# Warnings for our own targets.
add_library(rubble_warnings INTERFACE)
target_compile_options(rubble_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)

# Install layout (cmake/RubbleInstall.cmake). The plot scripts are found relative to the
# binary that runs them, in <prefix>/${CMAKE_INSTALL_DATADIR}/rubble/plots; the build tree
# links build/share/rubble/plots to adapters/plots (adapters/src/install_paths.cc).
include(GNUInstallDirs)
set(RUBBLE_PLOTS_RELDIR "${CMAKE_INSTALL_DATADIR}/rubble/plots")
option(RUBBLE_BUILD_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)

add_subdirectory(coupling)
add_subdirectory(dem_backend)
add_subdirectory(fem_backend)
add_subdirectory(adapters)
if(RUBBLE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/RubbleInstall.cmake)

if(RUBBLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
