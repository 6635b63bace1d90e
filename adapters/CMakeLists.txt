# rubble_adapters: file formats. The scene reader (TOML), the writers (JSON, CSV, VTK,
# HDF5 + XDMF), the plot scripts (plots/, matplotlib) and the `rubble` command line.
add_library(rubble_adapters
  src/scene_reader.cc
  src/result_writer.cc
  src/staged_output.cc
  src/hdf5_writer.cc
  src/specimen_writer.cc
  src/progress.cc
  src/scene_help.cc
  src/run_summary.cc
  src/install_paths.cc
  src/checkpoint_file.cc
)
target_include_directories(rubble_adapters PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rubble_adapters
  PUBLIC rubble_core rubble_coupling
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json HDF5::HDF5 rubble_warnings)
target_compile_definitions(rubble_adapters PRIVATE
  RUBBLE_VERSION="${PROJECT_VERSION}"
  RUBBLE_PLOTS_RELDIR="${RUBBLE_PLOTS_RELDIR}")
target_link_libraries(rubble_adapters PRIVATE ${CMAKE_DL_LIBS})
add_library(rubble::adapters ALIAS rubble_adapters)

# The executable: build/rubble
add_executable(rubble cli/main.cc)
target_link_libraries(rubble PRIVATE rubble_adapters rubble_dem rubble_fem rubble_warnings)
target_compile_definitions(rubble PRIVATE RUBBLE_VERSION="${PROJECT_VERSION}")
set_target_properties(rubble PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The engines' gravity cross-checks (examples/crosscheck/): build/rubble-crosscheck
add_executable(rubble-crosscheck cli/crosscheck.cc)
target_link_libraries(rubble-crosscheck PRIVATE rubble_adapters rubble_dem
                      nlohmann_json::nlohmann_json rubble_warnings)
set_target_properties(rubble-crosscheck PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
