# growth benchmarks: growth_bench prints the figures of docs/growth.md "Performance".
add_executable(growth_bench growth_bench.cpp)
target_link_libraries(growth_bench PRIVATE angio::growth angio::growth_service)
add_dependencies(bench growth_bench)
