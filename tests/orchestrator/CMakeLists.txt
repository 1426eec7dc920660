# Orchestrator tests: config, supervision and VTK output as unit tests; whole runs of angio-run
# (with the fake service, and with the real services once they are built) as e2e tests.
angio_add_test(orchestrator_unit_tests
  SOURCES config_test.cpp fidelity_test.cpp child_process_test.cpp vtk_writer_test.cpp coupling_scheme_test.cpp atomic_file_test.cpp
          stats_table_test.cpp
          e2e_support.cpp
  LIBS angio::orchestrator)
# The same values through the orchestrator's reader and through each service's Init handler.
angio_add_test(parameter_agreement_tests
  SOURCES parameter_agreement_test.cpp
  LIBS angio::orchestrator angio::growth_service angio::mechanics_service angio::mechanics_field)
target_compile_definitions(parameter_agreement_tests PRIVATE ANGIO_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

target_compile_definitions(orchestrator_unit_tests PRIVATE
  ANGIO_RUN_EXE="$<TARGET_FILE:angio-run>"  # e2e_support.cpp is shared; the unit tests never start angio-run
  ANGIO_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  ANGIO_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
  ANGIO_CHECK_VTK="${CMAKE_CURRENT_SOURCE_DIR}/check_vtk.py")

# A scriptable stand-in service (crash, hang, error, sleep on demand) on the real service host.
add_executable(angio_fake_service fake_service.cpp)
target_link_libraries(angio_fake_service PRIVATE angio::protocol)

# Whole sessions inside the test process (run_session with an extra observer), on the fake services.
angio_add_test(orchestrator_session_tests
  SOURCES session_observer_test.cpp
  LIBS angio::orchestrator
  LABEL e2e TIMEOUT 120)
add_dependencies(orchestrator_session_tests angio_fake_service)
target_compile_definitions(orchestrator_session_tests PRIVATE
  ANGIO_FAKE_SERVICE="$<TARGET_FILE:angio_fake_service>"
  ANGIO_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

angio_add_test(orchestrator_e2e_tests
  SOURCES run_e2e_test.cpp netns_e2e_test.cpp replay_e2e_test.cpp curve_e2e_test.cpp resume_e2e_test.cpp
          takeover_e2e_test.cpp
          e2e_support.cpp
  LIBS angio::orchestrator
  LABEL e2e TIMEOUT 120)
add_dependencies(orchestrator_e2e_tests angio-run angio-trace angio-keygen angio_fake_service)
set(_e2e_defs
  ANGIO_RUN_EXE="$<TARGET_FILE:angio-run>"
  ANGIO_TRACE_EXE="$<TARGET_FILE:angio-trace>"
  ANGIO_FAKE_SERVICE="$<TARGET_FILE:angio_fake_service>"
  ANGIO_KEYGEN_EXE="$<TARGET_FILE:angio-keygen>"
  ANGIO_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  ANGIO_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
  ANGIO_CHECK_VTK="${CMAKE_CURRENT_SOURCE_DIR}/check_vtk.py")
# The real services, as far as they exist in this build.
if(TARGET angio-growth)
  add_dependencies(orchestrator_e2e_tests angio-growth)
  list(APPEND _e2e_defs ANGIO_GROWTH_EXE="$<TARGET_FILE:angio-growth>")
endif()
if(TARGET angio-mechanics)
  add_dependencies(orchestrator_e2e_tests angio-mechanics)
  list(APPEND _e2e_defs ANGIO_MECHANICS_EXE="$<TARGET_FILE:angio-mechanics>")
endif()
target_compile_definitions(orchestrator_e2e_tests PRIVATE ${_e2e_defs})
