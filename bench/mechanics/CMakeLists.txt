# mechanics benchmarks
add_executable(mechanics_bench mechanics_bench.cpp)
target_link_libraries(mechanics_bench PRIVATE angio::mechanics_field OpenMP::OpenMP_CXX)
add_dependencies(bench mechanics_bench)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
endif()
