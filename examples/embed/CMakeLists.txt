# A host program built against an installed picgas:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<picgas install prefix>
#   cmake --build build-embed
cmake_minimum_required(VERSION 3.18)
project(picgas_embed LANGUAGES C)

# picgas::picgas brings PETSc (found again with pkg-config), HDF5 and MPI with it
find_package(picgas 0.2 REQUIRED)

add_executable(picgas-embed host.c)
target_link_libraries(picgas-embed PRIVATE picgas::picgas)
target_compile_options(picgas-embed PRIVATE -Wall -Wextra -Wno-unused-parameter)
