# The Python module (issue 15), with pytest from Debian (python3-pytest), run by Debian's
# python3 on the build tree's package (build/python/rubble).
add_test(NAME python.module
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.module PROPERTIES
  TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RUBBLE_SOURCE_DIR=${PROJECT_SOURCE_DIR};RUBBLE_EXE=$<TARGET_FILE:rubble>")
