# angio-trace: the trace inspection library (testable) and its command-line program.
add_library(angio_trace_inspect trace_inspect.cpp replay.cpp mesh_transfer.cpp)
target_include_directories(angio_trace_inspect PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_trace_inspect PUBLIC angio::protocol angio::geometry PRIVATE nlohmann_json::nlohmann_json)
add_library(angio::trace_inspect ALIAS angio_trace_inspect)

# Frames rebuilt from a trace use the orchestrator's own FrameWriter.
add_library(angio_trace_frames frames_from_trace.cpp)
target_link_libraries(angio_trace_frames PUBLIC angio::orchestrator angio::trace_inspect)
add_library(angio::trace_frames ALIAS angio_trace_frames)

add_executable(angio-trace angio_trace_main.cpp)
target_link_libraries(angio-trace PRIVATE angio::trace_inspect angio::trace_frames CLI11::CLI11)
