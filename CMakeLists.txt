cmake_minimum_required(VERSION 3.25)
project(angiocosim VERSION 0.1.0 LANGUAGES CXX)

# One build for the three programs and their libraries. Release by default: the
# mechanics solve is the hot path and users run studies with hundreds of solves.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANGIO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ANGIO_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(ANGIO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

# Rebuilds of several checkouts (worktrees, CI retries) share one compiler cache when ccache is
# installed; it changes no output, only how often the compiler runs.
find_program(ANGIO_CCACHE ccache)
if(ANGIO_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ANGIO_CCACHE})
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# All programs side by side in build/bin: angio-run finds angio-growth and angio-mechanics next to itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)
if(ANGIO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf 3.21 REQUIRED)
find_package(cppzmq REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(tinyxml2 REQUIRED)     # FEBio .feb meshes (geometry/mesh_files)
find_package(ZLIB REQUIRED)          # compressed VTK output (vtkZLibDataCompressor)
find_package(SuiteSparse REQUIRED)   # cmake/FindSuiteSparse.cmake: CHOLMOD + UMFPACK

# A build id recorded in every trace header: which sources produced a trace. Computed at every
# build by cmake/BuildId.cmake (a commit or an edit after configuring must change it); the
# target angio_build_id regenerates ${ANGIO_BUILD_ID_HEADER}, which only protocol/trace.cpp reads.
set(ANGIO_BUILD_ID_HEADER "${CMAKE_CURRENT_BINARY_DIR}/generated/angio_build_id.hpp")
add_custom_target(angio_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUTPUT=${ANGIO_BUILD_ID_HEADER}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/BuildId.cmake
  BYPRODUCTS ${ANGIO_BUILD_ID_HEADER}
  COMMENT "build id")

if(ANGIO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Each folder is one concept; the order follows the dependencies.
add_subdirectory(geometry)
add_subdirectory(model)
add_subdirectory(protocol)
add_subdirectory(mechanics_service)
add_subdirectory(growth_service)
add_subdirectory(orchestrator)
add_subdirectory(python)

# cmake --install BUILD --prefix PREFIX: the programs (angio-run finds the services next to
# itself), the scenes, the Python package (PYTHONPATH=PREFIX/share/angiocosim/python), the tools
# and the docs. Works as any user with a prefix that user can write.
include(GNUInstallDirs)
install(TARGETS angio-run angio-growth angio-mechanics angio-trace angio-keygen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/angiocosim/configs)
install(DIRECTORY ${PROJECT_BINARY_DIR}/python/angiocosim DESTINATION ${CMAKE_INSTALL_DATADIR}/angiocosim/python
        FILES_MATCHING PATTERN "*.py")
install(PROGRAMS tools/plot_run.py tools/study.py tools/calibrate.py tools/convergence_report.py
                 tools/reference_profile.py tools/fuzz_configs.py tools/stability_map_plot.py tools/symmetry_report.py
                 tools/square_gel_mirror_check.py tools/full_gel_figure.py tools/box_mesh.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/angiocosim/tools)
install(DIRECTORY tools/angio_study DESTINATION ${CMAKE_INSTALL_DATADIR}/angiocosim/tools
        FILES_MATCHING PATTERN "*.py" PATTERN "Snakefile")
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package of the same tree under /usr: `cpack -G DEB` in the build folder writes
# angiocosim_VERSION_ARCH.deb. dpkg-shlibdeps (dpkg-dev) finds the shared libraries the programs
# link (ZeroMQ, protobuf, yaml-cpp, SuiteSparse); the Python tools' modules are listed by hand.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME angiocosim)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "angiocosim developers <angiocosim@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "co-simulation of angiogenesis in collagen gels (growth + finite-strain mechanics)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-yaml, python3-numpy, python3-protobuf")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-matplotlib, python3-vtk9, snakemake, paraview")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)

if(ANGIO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ANGIO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
