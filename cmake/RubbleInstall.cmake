# Installs rubble as a relocatable CMake package (included at the end of the top-level
# CMakeLists.txt):
#   <prefix>/bin/rubble, rubble-crosscheck
#   <prefix>/include/rubble/...            the public headers of all five libraries
#   <prefix>/lib/librubble_*.a              the libraries, PIC (the Python module links them)
#   <prefix>/lib/cmake/rubble/              rubbleConfig.cmake, rubbleConfigVersion.cmake
#   <prefix>/share/rubble/plots/            the plot scripts (found relative to bin/)
#   <prefix>/share/rubble/examples/         the example scenes and examples/library
# Downstream: find_package(rubble) and target_link_libraries(app rubble::fem).
include(CMakePackageConfigHelpers)

set(RUBBLE_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/rubble")
set(_rubble_libs rubble_core rubble_coupling rubble_dem rubble_fem rubble_adapters)

# The Python module is a shared object that links the static libraries.
set_target_properties(${_rubble_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(rubble_core PROPERTIES EXPORT_NAME core)
set_target_properties(rubble_coupling PROPERTIES EXPORT_NAME coupling)
set_target_properties(rubble_dem PROPERTIES EXPORT_NAME dem)
set_target_properties(rubble_fem PROPERTIES EXPORT_NAME fem)
set_target_properties(rubble_adapters PROPERTIES EXPORT_NAME adapters)
# Named by the static libraries' link interfaces ($<LINK_ONLY:...>); carries nothing.
set_target_properties(rubble_warnings PROPERTIES EXPORT_NAME warnings)

install(TARGETS ${_rubble_libs} rubble_warnings
        EXPORT rubbleTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS rubble rubble-crosscheck RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(_dir coupling adapters dem_backend fem_backend)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/adapters/plots/ DESTINATION ${RUBBLE_PLOTS_RELDIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rubble/examples
        PATTERN "build" EXCLUDE PATTERN "__pycache__" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rubble)

install(EXPORT rubbleTargets NAMESPACE rubble:: DESTINATION ${RUBBLE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rubbleConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/rubbleConfig.cmake
                              INSTALL_DESTINATION ${RUBBLE_CMAKE_DIR}
                              PATH_VARS RUBBLE_PLOTS_RELDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/rubbleConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/rubbleConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/rubbleConfigVersion.cmake
        DESTINATION ${RUBBLE_CMAKE_DIR})

# The build tree finds its plot scripts as an installed tree does: build/share/rubble/plots.
get_filename_component(_plots_parent "${PROJECT_BINARY_DIR}/${RUBBLE_PLOTS_RELDIR}" DIRECTORY)
file(MAKE_DIRECTORY "${_plots_parent}")
if(NOT EXISTS "${PROJECT_BINARY_DIR}/${RUBBLE_PLOTS_RELDIR}")
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/adapters/plots"
       "${PROJECT_BINARY_DIR}/${RUBBLE_PLOTS_RELDIR}" SYMBOLIC)
endif()
