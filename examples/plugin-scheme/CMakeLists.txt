# Particle schemes built out of the tree, against an installed picgas only:
#   cmake -S examples/plugin-scheme -B build-plugin-scheme -DCMAKE_PREFIX_PATH=<picgas install prefix>
#   cmake --build build-plugin-scheme
cmake_minimum_required(VERSION 3.18)
project(picgas_plugin_scheme LANGUAGES C)
set(CMAKE_C_STANDARD 99)

# picgas::picgas brings PETSc (found again with pkg-config), HDF5 and MPI with it, and the
# include directory of <picgas.h> and of the implementation header <picgas/private/picimpl.h>
find_package(picgas 0.2 REQUIRED)
message(STATUS "picgas implementation header: ${picgas_IMPLEMENTATION_HEADER}")

add_executable(picgas-plugin-scheme host.c myindividual.c flip.c)
target_link_libraries(picgas-plugin-scheme PRIVATE picgas::picgas)
target_compile_options(picgas-plugin-scheme PRIVATE -Wall -Wextra -Wno-unused-parameter)
