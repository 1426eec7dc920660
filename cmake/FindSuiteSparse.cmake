# Debian's libsuitesparse-dev (5.12) ships no CMake config: find CHOLMOD and UMFPACK
# and the libraries they link against, and expose SuiteSparse::SuiteSparse.
find_path(SuiteSparse_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
set(_ss_libs cholmod umfpack amd camd colamd ccolamd suitesparseconfig)
set(SuiteSparse_LIBRARIES "")
foreach(_lib IN LISTS _ss_libs)
  find_library(SuiteSparse_${_lib}_LIBRARY NAMES ${_lib})
  if(SuiteSparse_${_lib}_LIBRARY)
    list(APPEND SuiteSparse_LIBRARIES "${SuiteSparse_${_lib}_LIBRARY}")
  endif()
endforeach()
find_package(BLAS)
find_package(LAPACK)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_INCLUDE_DIR SuiteSparse_cholmod_LIBRARY SuiteSparse_umfpack_LIBRARY
                SuiteSparse_suitesparseconfig_LIBRARY)

if(SuiteSparse_FOUND AND NOT TARGET SuiteSparse::SuiteSparse)
  add_library(SuiteSparse::SuiteSparse INTERFACE IMPORTED)
  target_include_directories(SuiteSparse::SuiteSparse INTERFACE "${SuiteSparse_INCLUDE_DIR}")
  target_link_libraries(SuiteSparse::SuiteSparse INTERFACE ${SuiteSparse_LIBRARIES}
                        ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
endif()
mark_as_advanced(SuiteSparse_INCLUDE_DIR)
