# tests of growth: the pure library, then the protocol layer (no sockets)
angio_add_test(growth_tests
  SOURCES growth_rules_test.cpp coupling_test.cpp determinism_test.cpp released_code_rules_test.cpp
          segment_tracer_test.cpp
  LIBS angio::growth angio::growth_service angio::checkpoint)
angio_add_test(growth_service_tests
  SOURCES service_test.cpp parameters_consumed_test.cpp
  LIBS angio::growth_service)
angio_add_test(growth_service_socket_tests
  SOURCES service_socket_test.cpp
  LIBS angio::growth_service
  TIMEOUT 60)
# x <-> y symmetry on a square gel: seeding over 40 seeds, growth rules over 10 mirror pairs.
angio_add_test(growth_symmetry_tests
  SOURCES symmetry_test.cpp
  LIBS angio::growth angio::growth_service
  LABEL unit)
