# PETSc and HDF5 for picgas: included by CMakeLists.txt and, installed beside it, by the
# picgasConfig.cmake of the package (find_package(picgas)). MPI is found before this file.
#
# PETSc (>= 3.18), as the imported target PkgConfig::PETSC:
#   1. PETSC_DIR (a cache variable, else the environment) with PETSC_ARCH (the same; empty for a
#      PETSc installed with --prefix): PETSc's own pkg-config file,
#      $PETSC_DIR/$PETSC_ARCH/lib/pkgconfig/PETSc.pc (or petsc.pc); nothing else is tried then;
#   2. else pkg-config's search path (PKG_CONFIG_PATH, then the system's: Debian's petsc-dev).
# HDF5 (PETSc's HDF5 viewer includes hdf5.h; picgas calls HDF5 too), as picgas_deps::HDF5:
#   1. the HDF5 PETSc was configured with: HDF5_INCLUDE and HDF5_LIB of PETSc's
#      lib/petsc/conf/petscvariables (beside its pkg-config file);
#   2. else CMake's FindHDF5 with HDF5_PREFER_PARALLEL ON (HDF5_ROOT, h5pcc on PATH, ...).
#   PICGAS_HDF5_FROM (AUTO, PETSC or FINDHDF5) takes one of them only.
# Each is checked by compiling and linking a program that opens a PETSc HDF5 viewer; a source
# that fails is reported and the next one tried; when none works configure stops with what was
# tried. Results: PICGAS_PETSC_PREFIX, PICGAS_PETSC_PC_DIR, PICGAS_PETSC_MODULE, PICGAS_PETSC_VERSION,
# PICGAS_HDF5_FOUND_BY, PICGAS_HDF5_INCLUDE_DIRS, PICGAS_HDF5_LINK (also as INTERNAL cache
# entries, for the package files and the tests).
#
# In the installed package (PICGAS_DEPS_RECORDED set by picgasConfig.cmake) PETSc is looked up in
# the directory the library was built against first, and HDF5 is the one recorded at build time.

include(CheckCSourceCompiles)
find_package(PkgConfig REQUIRED)

# ---- PETSc ----
if(NOT TARGET PkgConfig::PETSC)
  set(_picgas_petsc_dir "${PETSC_DIR}")
  if(_picgas_petsc_dir STREQUAL "" AND DEFINED ENV{PETSC_DIR})
    set(_picgas_petsc_dir "$ENV{PETSC_DIR}")
  endif()
  set(_picgas_petsc_arch "${PETSC_ARCH}")
  if(_picgas_petsc_arch STREQUAL "" AND DEFINED ENV{PETSC_ARCH})
    set(_picgas_petsc_arch "$ENV{PETSC_ARCH}")
  endif()
  set(_picgas_pc_dirs "")
  if(PICGAS_DEPS_RECORDED AND EXISTS "${PICGAS_PETSC_PC_DIR}")
    set(_picgas_pc_dirs "${PICGAS_PETSC_PC_DIR}")
    set(_picgas_petsc_how "the PETSc picgas was built with")
  elseif(NOT _picgas_petsc_dir STREQUAL "")
    set(_picgas_root "${_picgas_petsc_dir}")
    if(NOT _picgas_petsc_arch STREQUAL "")
      set(_picgas_root "${_picgas_petsc_dir}/${_picgas_petsc_arch}")
    endif()
    set(_picgas_pc_dirs "${_picgas_root}/lib/pkgconfig")
    set(_picgas_petsc_how "PETSC_DIR=${_picgas_petsc_dir} PETSC_ARCH=${_picgas_petsc_arch}")
    if(NOT EXISTS "${_picgas_root}/lib/pkgconfig/PETSc.pc" AND NOT EXISTS "${_picgas_root}/lib/pkgconfig/petsc.pc")
      message(FATAL_ERROR "picgas: no PETSc at PETSC_DIR=${_picgas_petsc_dir} PETSC_ARCH=${_picgas_petsc_arch}: "
        "neither ${_picgas_root}/lib/pkgconfig/PETSc.pc nor petsc.pc exists. PETSC_DIR is PETSc's source directory "
        "with PETSC_ARCH its build (configure's arch-... directory), or the --prefix of an installed PETSc with "
        "PETSC_ARCH empty; unset PETSC_DIR to find PETSc with pkg-config.")
    endif()
  else()
    set(_picgas_petsc_how "pkg-config")
  endif()
  # PETSc's own pkg-config directory first on PKG_CONFIG_PATH for the look-up, the module's two
  # names in turn
  set(_picgas_saved_pcpath "$ENV{PKG_CONFIG_PATH}")
  if(_picgas_pc_dirs)
    set(ENV{PKG_CONFIG_PATH} "${_picgas_pc_dirs}:$ENV{PKG_CONFIG_PATH}")
  endif()
  foreach(_picgas_name PETSc petsc)
    if(NOT TARGET PkgConfig::PETSC)
      pkg_check_modules(PETSC QUIET IMPORTED_TARGET ${_picgas_name}>=3.18)
      if(PETSC_FOUND)
        pkg_get_variable(PICGAS_PETSC_PC_DIR ${_picgas_name} pcfiledir)
        set(PICGAS_PETSC_MODULE ${_picgas_name})
      endif()
    endif()
  endforeach()
  set(ENV{PKG_CONFIG_PATH} "${_picgas_saved_pcpath}")
  if(NOT TARGET PkgConfig::PETSC)
    message(FATAL_ERROR "picgas: PETSc >= 3.18 not found (${_picgas_petsc_how}): no pkg-config module PETSc or petsc "
      "of version 3.18 or newer. Set PETSC_DIR and PETSC_ARCH (environment or -D) to a PETSc "
      "of one's own, or add its lib/pkgconfig to PKG_CONFIG_PATH (Debian: apt-get install petsc-dev; Spack: spack "
      "load petsc).")
  endif()
  if(NOT _picgas_pc_dirs STREQUAL "")
    get_filename_component(_picgas_want "${_picgas_pc_dirs}" REALPATH)
    get_filename_component(_picgas_got "${PICGAS_PETSC_PC_DIR}" REALPATH)
    if(NOT _picgas_want STREQUAL _picgas_got)
      message(FATAL_ERROR "picgas: PETSc of ${_picgas_petsc_how} is in ${_picgas_want}, but pkg-config found "
        "${_picgas_got} (a version < 3.18 there?)")
    endif()
  endif()
  set(PICGAS_PETSC_PREFIX "${PETSC_PREFIX}")
  set(PICGAS_PETSC_VERSION "${PETSC_VERSION}")
  if(NOT PICGAS_DEPS_RECORDED)
    message(STATUS "picgas: PETSc ${PETSC_VERSION} at ${PETSC_PREFIX} (${_picgas_petsc_how}: ${PICGAS_PETSC_PC_DIR})")
    set(PICGAS_PETSC_PREFIX "${PICGAS_PETSC_PREFIX}" CACHE INTERNAL "prefix of the PETSc picgas builds with")
    set(PICGAS_PETSC_VERSION "${PICGAS_PETSC_VERSION}" CACHE INTERNAL "version of the PETSc picgas builds with")
    set(PICGAS_PETSC_PC_DIR "${PICGAS_PETSC_PC_DIR}" CACHE INTERNAL "directory of the PETSc.pc picgas builds with")
    set(PICGAS_PETSC_MODULE "${PICGAS_PETSC_MODULE}" CACHE INTERNAL "name of the pkg-config module of that PETSc")
  endif()
endif()

# ---- HDF5 ----
# _picgas_hdf5_try(how includes link): picgas_deps::HDF5 with these include directories and link
# items, kept if a program that opens a PETSc HDF5 viewer compiles and links with it and PETSc
function(_picgas_hdf5_try how includes link)
  string(MAKE_C_IDENTIFIER "${how}" id)
  if(NOT TARGET _picgas_hdf5_${id})
    add_library(_picgas_hdf5_${id} INTERFACE IMPORTED)
    set_target_properties(_picgas_hdf5_${id} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${includes}"
      INTERFACE_LINK_LIBRARIES "${link}")
  endif()
  set(CMAKE_REQUIRED_LIBRARIES PkgConfig::PETSC _picgas_hdf5_${id} MPI::MPI_C)
  set(CMAKE_REQUIRED_QUIET ON)
  # the result is cached per source and per PETSc
  string(MAKE_C_IDENTIFIER "${PICGAS_PETSC_PREFIX}" pid)
  check_c_source_compiles("
#include <petscviewerhdf5.h>
#include <hdf5.h>
int main(int argc, char **argv) { PetscViewer v; (void)argc; (void)argv; (void)H5open(); return PetscViewerHDF5Open(PETSC_COMM_SELF, \"x.h5\", FILE_MODE_READ, &v) ? 0 : 1; }"
    PICGAS_HDF5_WORKS_${id}_${pid})
  set(_picgas_hdf5_ok ${PICGAS_HDF5_WORKS_${id}_${pid}} PARENT_SCOPE)
endfunction()

if(NOT TARGET picgas_deps::HDF5)
  if(NOT PICGAS_DEPS_RECORDED)
    set(PICGAS_HDF5_FROM AUTO CACHE STRING "Where picgas takes HDF5 from: AUTO (PETSc's configuration, else FindHDF5), PETSC or FINDHDF5")
    set_property(CACHE PICGAS_HDF5_FROM PROPERTY STRINGS AUTO PETSC FINDHDF5)
    string(TOUPPER "${PICGAS_HDF5_FROM}" _picgas_from)
    if(NOT _picgas_from MATCHES "^(AUTO|PETSC|FINDHDF5)$")
      message(FATAL_ERROR "picgas: PICGAS_HDF5_FROM=${PICGAS_HDF5_FROM}: must be AUTO, PETSC or FINDHDF5")
    endif()
  else()
    set(_picgas_from RECORDED)
  endif()
  set(_picgas_tried "")
  set(_picgas_hdf5_ok FALSE)
  if(PICGAS_DEPS_RECORDED)
    # the installed package: the HDF5 of the build, not checked again
    add_library(_picgas_hdf5_recorded INTERFACE IMPORTED)
    set_target_properties(_picgas_hdf5_recorded PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${PICGAS_HDF5_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${PICGAS_HDF5_LINK}")
    set(_picgas_hdf5_ok TRUE)
    set(_picgas_id recorded)
  endif()
  # 1. PETSc's configuration
  if(NOT _picgas_hdf5_ok AND _picgas_from MATCHES "^(AUTO|PETSC)$")
    set(_picgas_vars "${PICGAS_PETSC_PREFIX}/lib/petsc/conf/petscvariables")
    if(NOT EXISTS "${_picgas_vars}")
      list(APPEND _picgas_tried "PETSc's configuration: no ${_picgas_vars}")
    else()
      file(STRINGS "${_picgas_vars}" _picgas_inc REGEX "^HDF5_INCLUDE *=")
      file(STRINGS "${_picgas_vars}" _picgas_lib REGEX "^HDF5_LIB *=")
      if(NOT _picgas_lib)
        list(APPEND _picgas_tried "PETSc's configuration: ${_picgas_vars} has no HDF5_LIB (PETSc configured without HDF5?)")
      else()
        string(REGEX REPLACE "^HDF5_INCLUDE *= *" "" _picgas_inc "${_picgas_inc}")
        string(REGEX REPLACE "^HDF5_LIB *= *" "" _picgas_lib "${_picgas_lib}")
        separate_arguments(_picgas_inc UNIX_COMMAND "${_picgas_inc}")
        separate_arguments(_picgas_lib UNIX_COMMAND "${_picgas_lib}")
        set(PICGAS_HDF5_INCLUDE_DIRS "")
        foreach(_picgas_f ${_picgas_inc})
          if(_picgas_f MATCHES "^-I(.+)$")
            list(APPEND PICGAS_HDF5_INCLUDE_DIRS "${CMAKE_MATCH_1}")
          endif()
        endforeach()
        # -L and -l as they are (they work in target_link_libraries), -Wl,... too
        set(PICGAS_HDF5_LINK ${_picgas_lib})
        _picgas_hdf5_try("petscvariables" "${PICGAS_HDF5_INCLUDE_DIRS}" "${PICGAS_HDF5_LINK}")
        if(_picgas_hdf5_ok)
          set(PICGAS_HDF5_FOUND_BY "PETSc's configuration (${_picgas_vars})")
          set(_picgas_id petscvariables)
        else()
          list(APPEND _picgas_tried "PETSc's configuration (${_picgas_vars}: -I${PICGAS_HDF5_INCLUDE_DIRS} ${PICGAS_HDF5_LINK}): a PETSc HDF5 viewer program does not build with it")
        endif()
      endif()
    endif()
  endif()
  # 2. FindHDF5, parallel HDF5 preferred
  if(NOT _picgas_hdf5_ok AND _picgas_from MATCHES "^(AUTO|FINDHDF5)$")
    set(HDF5_PREFER_PARALLEL ON)
    find_package(HDF5 COMPONENTS C QUIET)
    if(NOT HDF5_FOUND)
      list(APPEND _picgas_tried "CMake's FindHDF5 (HDF5_PREFER_PARALLEL ON): not found (set HDF5_ROOT, or put h5pcc on PATH)")
    else()
      set(PICGAS_HDF5_INCLUDE_DIRS ${HDF5_C_INCLUDE_DIRS})
      if(NOT PICGAS_HDF5_INCLUDE_DIRS)
        set(PICGAS_HDF5_INCLUDE_DIRS ${HDF5_INCLUDE_DIRS})
      endif()
      set(PICGAS_HDF5_LINK ${HDF5_C_LIBRARIES})
      if(NOT PICGAS_HDF5_LINK)
        set(PICGAS_HDF5_LINK ${HDF5_LIBRARIES})
      endif()
      _picgas_hdf5_try("findhdf5" "${PICGAS_HDF5_INCLUDE_DIRS}" "${PICGAS_HDF5_LINK}")
      if(_picgas_hdf5_ok)
        set(PICGAS_HDF5_FOUND_BY "FindHDF5 (HDF5 ${HDF5_VERSION}, parallel: ${HDF5_IS_PARALLEL})")
        set(_picgas_id findhdf5)
        if(NOT HDF5_IS_PARALLEL)
          message(WARNING "picgas: FindHDF5 found a serial HDF5 (${PICGAS_HDF5_INCLUDE_DIRS}); PETSc's parallel HDF5 output needs the HDF5 PETSc was built with")
        endif()
      else()
        list(APPEND _picgas_tried "CMake's FindHDF5 (${PICGAS_HDF5_INCLUDE_DIRS}; ${PICGAS_HDF5_LINK}): a PETSc HDF5 viewer program does not build with it")
      endif()
    endif()
  endif()
  if(NOT _picgas_hdf5_ok)
    list(JOIN _picgas_tried "\n  " _picgas_tried)
    message(FATAL_ERROR "picgas: no HDF5 that builds with PETSc ${PICGAS_PETSC_VERSION} (${PICGAS_PETSC_PREFIX}); "
      "PICGAS_HDF5_FROM=${PICGAS_HDF5_FROM}. Tried:\n  ${_picgas_tried}\n"
      "picgas needs the HDF5 PETSc was configured with (PETSc's --download-hdf5 or --with-hdf5-dir=...; "
      "Spack: petsc +hdf5 +mpi); set HDF5_ROOT to find it with FindHDF5.")
  endif()
  add_library(picgas_deps::HDF5 INTERFACE IMPORTED)
  set_target_properties(picgas_deps::HDF5 PROPERTIES INTERFACE_LINK_LIBRARIES _picgas_hdf5_${_picgas_id})
  if(NOT PICGAS_DEPS_RECORDED)
    message(STATUS "picgas: HDF5 from ${PICGAS_HDF5_FOUND_BY}")
    set(PICGAS_HDF5_FOUND_BY "${PICGAS_HDF5_FOUND_BY}" CACHE INTERNAL "where picgas's HDF5 comes from")
    set(PICGAS_HDF5_INCLUDE_DIRS "${PICGAS_HDF5_INCLUDE_DIRS}" CACHE INTERNAL "HDF5 include directories of picgas")
    set(PICGAS_HDF5_LINK "${PICGAS_HDF5_LINK}" CACHE INTERNAL "HDF5 link items of picgas")
  endif()
endif()
