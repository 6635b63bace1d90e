# rubble_fem: the crack solvers behind rubble::CrackSolver, on deal.II 9.4.
#   xfem/      Heaviside-enriched FE_Q XFEM with Hoek-Brown failure (issue: XFEM solver)
#   fem_line/  the FEM breakage-path predictor the paper compares against
add_library(rubble_fem
  src/register.cc
  src/hoek_brown.cc
  src/critical_distance.cc
  src/structured_mesh.cc
  src/unstructured_mesh.cc
  src/xfem_model.cc
  src/xfem_solver.cc
  src/fem_line_solver.cc
  src/crack_fields.cc
)
target_include_directories(rubble_fem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# deal_ii_setup_target uses the plain target_link_libraries signature, so we do too.
target_link_libraries(rubble_fem rubble_core)
# -Wno-missing-braces: deal.II's flags turn on a warning against std::array brace elision,
# which is standard C++ (since C++14) and what the code uses.
deal_ii_setup_target(rubble_fem)
target_compile_options(rubble_fem PRIVATE -Wall -Wextra -Wno-missing-braces)
add_library(rubble::fem ALIAS rubble_fem)
