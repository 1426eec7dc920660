angio_add_test(protocol_tests
  SOURCES messages_test.cpp transport_test.cpp trace_test.cpp defaults_test.cpp parameters_test.cpp checkpoint_blob_test.cpp
  LIBS angio::protocol angio::checkpoint)

# angio-trace: its library directly, and the program as a user runs it.
angio_add_test(trace_tool_tests SOURCES trace_tool_test.cpp mesh_transfer_test.cpp
  LIBS angio::trace_inspect nlohmann_json::nlohmann_json)
target_compile_definitions(trace_tool_tests PRIVATE ANGIO_TRACE_EXE="$<TARGET_FILE:angio-trace>")
add_dependencies(trace_tool_tests angio-trace)
