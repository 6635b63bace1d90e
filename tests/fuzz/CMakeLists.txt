# Fuzz targets built with GCC and replay_main.cc, so that ctest runs them (scripts/fuzz builds
# the libFuzzer forms of the scene and geometry targets with clang). The crack-analysis target
# replays its corpus and 500 deterministic mutants of it (about 12 s in Release; also under
# ASan + UBSan in CI's sanitizer stage). A finding aborts the test.
add_executable(fuzz_crack_analysis fuzz_crack_analysis.cc replay_main.cc)
target_link_libraries(fuzz_crack_analysis PRIVATE rubble_fem rubble_warnings)
add_test(NAME fuzz.crack_analysis
         COMMAND fuzz_crack_analysis --mutations 500 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/crack)
