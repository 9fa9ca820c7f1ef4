# The C test programs (included from the top-level CMakeLists.txt when BUILD_TESTING is on; they
# land in build/bin/ with the program).

# Host programs of the Python tests: a scene (tests/test_external_scene.py) and the plug-ins of
# every family (tests/test_plugins.py) registered through the public API
add_executable(picgas-test-scene external_scene.c)
target_link_libraries(picgas-test-scene PRIVATE picgas)
target_compile_options(picgas-test-scene PRIVATE ${PICGAS_WARNING_FLAGS})
add_executable(picgas-test-plugins plugins.c)
target_link_libraries(picgas-test-plugins PRIVATE picgas)
target_compile_options(picgas-test-plugins PRIVATE ${PICGAS_WARNING_FLAGS})

# Unit tests (ctest -L unit): the pieces that can be tested alone, each a program whose exit
# status says whether all its checks passed (unit_check.h).
# The library's internal functions (PETSC_INTERN) are hidden in the shared library, so the tests
# that need them link the library's own object files, as a static archive (not compiled again).
# A test may also #include a source file for its static functions (unit_grid.c: grid.c); the
# archive's copy of that file is then never taken.
add_library(picgas-unit-objects STATIC $<TARGET_OBJECTS:picgas>)
target_include_directories(picgas-unit-objects PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(picgas-unit-objects PUBLIC PkgConfig::PETSC picgas_deps::HDF5 MPI::MPI_C m)

# picgas_unit_test(name lib): the program picgas-unit-NAME from NAME.c (name unit_NAME), linked
# with lib: the shared library (public API and the headers' inline functions) or the objects
# (internal functions too); the ctest test unit_NAME, label "unit"
function(picgas_unit_test name lib)
  string(REPLACE "_" "-" exe "picgas-${name}")
  add_executable(${exe} ${name}.c)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${exe} PRIVATE ${lib})
  target_compile_options(${exe} PRIVATE ${PICGAS_WARNING_FLAGS})
  add_test(NAME ${name} COMMAND ${exe})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 300)
endfunction()
picgas_unit_test(unit_riemann picgas)
picgas_unit_test(unit_cellsearch picgas)
picgas_unit_test(unit_grid picgas-unit-objects)
picgas_unit_test(unit_deposit picgas-unit-objects)

# the deposit again on 2 ranks: ghost deposits summed into their owners, particles migrated
# (Open MPI: allowed as root, as in containers and CI, and on fewer cores than ranks)
if(MPIEXEC_EXECUTABLE)
  add_test(NAME unit_deposit_2ranks
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:picgas-unit-deposit> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(unit_deposit_2ranks PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()
