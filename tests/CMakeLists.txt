# One test executable per component, registered with CTest through gtest_discover_tests.
# Labels let CI and developers pick: ctest -L unit, -L e2e.
function(angio_add_test name)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(geometry)
add_subdirectory(protocol)
add_subdirectory(mechanics)
add_subdirectory(growth)
add_subdirectory(orchestrator)
add_subdirectory(conformance)
add_subdirectory(tools)
add_subdirectory(fuzz)
