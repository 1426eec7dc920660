# The mechanics conformance suite: protocol-level behaviour every mechanics backend must show,
# run against the real executable (one process per test). A third-party backend is checked with
#   ANGIO_CONFORMANCE_COMMAND="/path/to/backend --bind" ANGIO_CONFORMANCE_BACKENDS=name build/bin/mechanics_conformance_tests
if(TARGET angio-mechanics)
  angio_add_test(mechanics_conformance_tests SOURCES mechanics_conformance_test.cpp
    LIBS angio::orchestrator angio::protocol LABEL conformance)
  target_compile_definitions(mechanics_conformance_tests PRIVATE
    ANGIO_MECHANICS_EXE="$<TARGET_FILE:angio-mechanics>")
  add_dependencies(mechanics_conformance_tests angio-mechanics)
endif()
