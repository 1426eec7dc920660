# growth benchmarks: growth_bench prints the figures of docs/growth.md "Performance".
add_executable(growth_bench growth_bench.cpp)
target_link_libraries(growth_bench PRIVATE angio::growth angio::growth_service)
add_dependencies(bench growth_bench)
# growth_symmetry: x <-> y angle histograms of growth alone on a square gel (docs/growth.md).
add_executable(growth_symmetry growth_symmetry.cpp)
target_link_libraries(growth_symmetry PRIVATE angio::growth angio::growth_service)
add_dependencies(bench growth_symmetry)
# growth_mirror: a network and its x <-> y mirror image grown side by side (docs/growth.md).
add_executable(growth_mirror growth_mirror.cpp)
target_link_libraries(growth_mirror PRIVATE angio::growth angio::growth_service)
add_dependencies(bench growth_mirror)
