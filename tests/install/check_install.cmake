# cmake -P script behind the test install.library_example (see CMakeLists.txt beside it).
cmake_minimum_required(VERSION 3.22)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(installed "${WORK_DIR}/installed")
set(moved "${WORK_DIR}/moved")

# 1. Install, then move the prefix: nothing may point back to where it was installed.
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${installed}")
file(RENAME "${installed}" "${moved}")
foreach(f lib/cmake/rubble/rubbleConfig.cmake lib/cmake/rubble/rubbleConfigVersion.cmake
          bin/rubble include/rubble/crack_solver.h ${RUBBLE_PLOTS_RELDIR}/plot_common.py
          share/rubble/examples/quickstart.toml share/rubble/examples/library/CMakeLists.txt)
  if(NOT EXISTS "${moved}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# 2. The installed program finds its plot scripts relative to itself.
run("${moved}/bin/rubble" --version)
string(FIND "${run_output}" "plot scripts: ${moved}/${RUBBLE_PLOTS_RELDIR}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the moved rubble does not find its plot scripts:\n${run_output}")
endif()

# 3. A downstream project: find_package(rubble), link rubble::fem, build, run.
set(launcher "")
if(CXX_LAUNCHER)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
run(${CMAKE_COMMAND} -S "${EXAMPLE_DIR}" -B "${WORK_DIR}/example" "-DCMAKE_PREFIX_PATH=${moved}"
    "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" ${launcher})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/example")
run("${WORK_DIR}/example/analyse_particle")
set(downstream "${run_output}")

# 4. The same analysis in-tree: the outputs agree digit for digit.
run("${INTREE}")
if(NOT downstream STREQUAL run_output)
  message(FATAL_ERROR "installed and in-tree analyses differ:\n--- installed\n${downstream}"
                      "--- in-tree\n${run_output}")
endif()
string(FIND "${downstream}" "outcome broken" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the example particle did not break:\n${downstream}")
endif()
# 5. The installed Python module imports from the moved prefix and finds its plot scripts.
if(PYTHON_DIR)
  # (in a file: a ';' in an argument would split it in run()'s list)
  file(WRITE "${WORK_DIR}/where.py"
       "import rubble\nprint(rubble.__file__)\nprint('plots:', rubble.plots_dir())\n")
  run(${CMAKE_COMMAND} -E env "PYTHONPATH=${moved}/${PYTHON_DIR}" /usr/bin/python3
      "${WORK_DIR}/where.py")
  string(FIND "${run_output}" "${moved}/${PYTHON_DIR}/rubble/__init__.py" at_module)
  string(FIND "${run_output}" "plots: ${moved}/${RUBBLE_PLOTS_RELDIR}" at_plots)
  if(at_module EQUAL -1 OR at_plots EQUAL -1)
    message(FATAL_ERROR "the installed Python module is not self-contained:\n${run_output}")
  endif()
endif()
message(STATUS "installed example agrees with the in-tree one:\n${downstream}")
file(REMOVE_RECURSE "${WORK_DIR}")
