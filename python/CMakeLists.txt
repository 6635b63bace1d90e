# The Python module `rubble` (pybind11 from Debian, for Debian's /usr/bin/python3):
#   build/python/rubble/      importable with PYTHONPATH=build/python
#   <prefix>/lib/python3/dist-packages/rubble/   installed (on sys.path for /usr/local)
# The compiled part is rubble/_rubble*.so; rubble/__init__.py adds the Python-side helpers.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3 (not a pyenv one)")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(RUBBLE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE PATH
    "Where the Python package is installed, relative to the prefix")
set(_pkg ${CMAKE_CURRENT_BINARY_DIR}/rubble)

# NO_EXTRAS: no LTO (linking against deal.II's hundreds of libraries is slow enough); the
# gold linker, as deal.II's programs use it.
pybind11_add_module(_rubble MODULE NO_EXTRAS src/module.cc)
set_target_properties(_rubble PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# --exclude-libs,ALL: the static libraries' symbols bind inside the module (direct calls, no
# PLT in the DEM loop), as in the `rubble` program.
target_link_options(_rubble PRIVATE -fuse-ld=gold -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
target_link_libraries(_rubble PRIVATE rubble_adapters rubble_coupling rubble_dem rubble_fem
                                      nlohmann_json::nlohmann_json)
set_target_properties(_rubble PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg})

# The pure-Python part, copied next to the module at build time.
set(_py_files __init__.py)
foreach(_f ${_py_files})
  add_custom_command(TARGET _rubble POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different
                             ${CMAKE_CURRENT_SOURCE_DIR}/rubble/${_f} ${_pkg}/${_f})
  install(FILES rubble/${_f} DESTINATION ${RUBBLE_PYTHON_INSTALL_DIR}/rubble)
endforeach()
install(TARGETS _rubble LIBRARY DESTINATION ${RUBBLE_PYTHON_INSTALL_DIR}/rubble)
target_compile_definitions(_rubble PRIVATE RUBBLE_VERSION="${PROJECT_VERSION}")
