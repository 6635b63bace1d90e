# The installed package (issue 15): install into a temporary prefix, move the prefix (the
# tree must be relocatable), build examples/library against it with find_package(rubble),
# run it and compare its output with the same source built in-tree against the build's
# libraries. The installed `rubble` must find its plot scripts in the moved prefix.
add_executable(analyse_particle_intree ${PROJECT_SOURCE_DIR}/examples/library/analyse_particle.cc)
target_link_libraries(analyse_particle_intree PRIVATE rubble_fem)

set(_python_dir "")
if(RUBBLE_BUILD_PYTHON)
  set(_python_dir ${RUBBLE_PYTHON_INSTALL_DIR})
endif()
add_test(NAME install.library_example
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/library
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DINTREE=$<TARGET_FILE:analyse_particle_intree>
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DRUBBLE_PLOTS_RELDIR=${RUBBLE_PLOTS_RELDIR}
                 -DPYTHON_DIR=${_python_dir}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
# Installs the whole build tree: nothing else may install or read work/ at the same time.
set_tests_properties(install.library_example PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
