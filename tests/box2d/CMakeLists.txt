rubble_test(test_box2d_engine SOURCES test_box2d_engine.cc LIBS rubble_dem)
# The cross-check program, run as users run it (scene examples/crosscheck/resting.toml).
rubble_test(test_crosscheck SOURCES test_crosscheck.cc LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_crosscheck PRIVATE
  RUBBLE_CROSSCHECK_EXE="$<TARGET_FILE:rubble-crosscheck>"
  RUBBLE_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(test_crosscheck rubble-crosscheck)
# The boundaries driven by the stage runner (small samples), and inelastic impacts.
rubble_test(test_box2d_boundaries SOURCES test_box2d_boundaries.cc LIBS rubble_dem rubble_coupling)
