# angio-run: config (YAML -> typed, validated), process supervision, the coupling scheme, the
# observers that write the outputs, and the session that drives them. A library holds everything
# but main() so the tests link the same code.
# The fidelity table this build ships, compiled in from its JSON (re-read when the file changes).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/fidelity/lac_fidelity_table.json ANGIO_FIDELITY_TABLE_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS fidelity/lac_fidelity_table.json)
configure_file(fidelity/shipped_fidelity_table.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_fidelity_table.cpp @ONLY)

add_library(angio_orchestrator
  config/run_config.cpp
  config/yaml_document.cpp
  fidelity/fidelity_table.cpp
  fidelity/fidelity_choice.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/shipped_fidelity_table.cpp
  supervision/child_process.cpp
  supervision/interrupt.cpp
  supervision/failure.cpp
  supervision/service_link.cpp
  coupling/serial_lockstep.cpp
  coupling/scheme_choice.cpp
  output/atomic_file.cpp
  output/vtk_writer.cpp
  output/vessel_frame.cpp
  output/run_directory.cpp
  output/progress.cpp
  observers/frames.cpp
  observers/stats.cpp
  observers/checkpoints.cpp
  observers/progress_lines.cpp
  observers/run_record.cpp
  session/init_messages.cpp
  session/services.cpp
  session/run_resumption.cpp
  session/session.cpp)
target_include_directories(angio_orchestrator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_orchestrator PUBLIC angio::protocol angio::checkpoint angio::geometry angio::mesh_files angio::model yaml-cpp
                      nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
add_library(angio::orchestrator ALIAS angio_orchestrator)

add_executable(angio-run main.cpp)
target_link_libraries(angio-run PRIVATE angio::orchestrator CLI11::CLI11)

add_subdirectory(trace_tool)
