# The command line, run as users run it: exit status, messages, files written or not.
rubble_test(test_cli SOURCES test_cli.cc LIBS rubble_core HDF5::HDF5)
target_compile_definitions(test_cli PRIVATE RUBBLE_EXE="$<TARGET_FILE:rubble>"
                                            RUBBLE_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(test_cli rubble)
rubble_test(test_progress SOURCES test_progress.cc LIBS rubble_adapters)
target_compile_definitions(test_progress PRIVATE RUBBLE_EXE="$<TARGET_FILE:rubble>"
                                                 RUBBLE_EXAMPLES="${PROJECT_SOURCE_DIR}/examples"
                                                 RUBBLE_SOURCE="${PROJECT_SOURCE_DIR}")
add_dependencies(test_progress rubble)
# Reliability of the command line (issue 13): validation before work, honest outcomes,
# output folders that never mix runs, signals.
rubble_test(test_reliability SOURCES test_reliability.cc LIBS rubble_core rubble_adapters)
target_compile_definitions(test_reliability PRIVATE RUBBLE_EXE="$<TARGET_FILE:rubble>"
                                                    RUBBLE_EXAMPLES="${PROJECT_SOURCE_DIR}/examples"
                                                    RUBBLE_VERSION="${PROJECT_VERSION}")
add_dependencies(test_reliability rubble)
