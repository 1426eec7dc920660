# growth_service (issue 4): the pure growth library (no ZeroMQ, no protocol), the service layer
# (v1 messages <-> library) and the angio-growth executable.
add_library(angio_growth
  growth_parameters.cpp
  ecm_field.cpp
  segment_tracer.cpp
  segment_index.cpp
  alignment.cpp
  growth_model.cpp
  released_code_rules.cpp)
target_include_directories(angio_growth PUBLIC ${PROJECT_SOURCE_DIR})
# angio::checkpoint: checkpoints are GrowthState messages (serialisation only, no transport).
target_link_libraries(angio_growth PUBLIC angio::geometry angio::model PRIVATE angio::checkpoint OpenMP::OpenMP_CXX)
add_library(angio::growth ALIAS angio_growth)

# Protocol layer: v1 messages <-> library calls (no sockets, tested directly).
add_library(angio_growth_service growth_service.cpp)
target_link_libraries(angio_growth_service PUBLIC angio::growth angio::protocol)
target_compile_definitions(angio_growth_service PRIVATE ANGIO_GROWTH_VERSION="${PROJECT_VERSION}")
add_library(angio::growth_service ALIAS angio_growth_service)

add_executable(angio-growth main.cpp)
target_link_libraries(angio-growth PRIVATE angio::growth_service)
