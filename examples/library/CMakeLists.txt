# A program that uses rubble as a library: one rock particle under contact loads, analysed by
# the crack solver through the public interface (rubble/crack_solver.h, the registry).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<rubble's install prefix>
#   cmake --build build && build/analyse_particle [load in N]
cmake_minimum_required(VERSION 3.22)
project(analyse_particle LANGUAGES C CXX)

find_package(rubble 0.1 REQUIRED)

add_executable(analyse_particle analyse_particle.cc)
target_compile_features(analyse_particle PRIVATE cxx_std_17)
target_link_libraries(analyse_particle PRIVATE rubble::fem)
