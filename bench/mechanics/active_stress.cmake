# Active sprout stress field benchmark (included from bench/mechanics/CMakeLists.txt).
# Plain main printing markdown tables: see docs/active_stress.md for the command and figures.
add_executable(active_stress_bench ${CMAKE_CURRENT_LIST_DIR}/active_stress_bench.cpp)
target_link_libraries(active_stress_bench PRIVATE angio::active_stress angio::geometry OpenMP::OpenMP_CXX)
add_dependencies(bench active_stress_bench)
