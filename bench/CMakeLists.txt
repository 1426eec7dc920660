# Benchmarks print the figures the issues ask for; they are never part of the test suite.
# Build: cmake --build build --target bench ; run: see docs/performance.md.
add_custom_target(bench)
add_subdirectory(mechanics)
add_subdirectory(growth)
