# mechanics benchmarks
add_executable(mechanics_bench mechanics_bench.cpp)
target_link_libraries(mechanics_bench PRIVATE angio::mechanics_field OpenMP::OpenMP_CXX)
add_dependencies(bench mechanics_bench)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
endif()
# The 16³ neo-Hookean block (a problem any FE code can repeat) and the linear-solver comparison.
add_executable(block_bench block_bench.cpp)
target_link_libraries(block_bench PRIVATE angio::mechanics OpenMP::OpenMP_CXX)
add_executable(linear_solver_bench linear_solver_bench.cpp)
target_link_libraries(linear_solver_bench PRIVATE angio::mechanics_field OpenMP::OpenMP_CXX)
add_dependencies(bench block_bench linear_solver_bench)
# Stability maps (issue 13): the mechanics handler over load, step, τ/Δt, Newton variants and ν.
add_executable(stability_map stability_map.cpp)
target_include_directories(stability_map PRIVATE ${PROJECT_SOURCE_DIR}/tests/mechanics)
target_link_libraries(stability_map PRIVATE angio::mechanics_service angio::mechanics_field CLI11::CLI11 OpenMP::OpenMP_CXX)
add_dependencies(bench stability_map)
