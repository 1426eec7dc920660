# Protocol v1: generated messages, envelope rules, mesh codec, ZeroMQ transport and traces.
# Everything the three programs share about talking to each other lives here.
add_library(angio_protocol_messages angiocosim/v1/parameter_options.proto angiocosim/v1/messages.proto)
protobuf_generate(TARGET angio_protocol_messages
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(angio_protocol_messages PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(angio_protocol_messages PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(angio_protocol_messages PRIVATE -w)

# Checkpoints: the state messages and their sealed envelope (version, checksum). Protobuf only,
# no transport, so that the pure mechanics and growth libraries can write their own state.
add_library(angio_checkpoint_messages angiocosim/v1/checkpoint.proto)
protobuf_generate(TARGET angio_checkpoint_messages
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(angio_checkpoint_messages PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(angio_checkpoint_messages PUBLIC protobuf::libprotobuf)
target_compile_options(angio_checkpoint_messages PRIVATE -w)
add_library(angio_checkpoint checkpoint_blob.cpp)
target_include_directories(angio_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_checkpoint PUBLIC angio_checkpoint_messages)
add_library(angio::checkpoint ALIAS angio_checkpoint)

add_library(angio_protocol
  envelope.cpp
  defaults.cpp
  parameters.cpp
  parameter_rules.cpp
  parameter_reference.cpp
  backend_properties.cpp
  mesh_codec.cpp
  transport.cpp
  service_host.cpp
  curve_authenticator.cpp
  service_client.cpp
  trace.cpp
  network_reference.cpp
  kinematics_reference.cpp
  resource_limits.cpp
  boundary_conditions.cpp
  reply_checks.cpp
  version.cpp)
target_include_directories(angio_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_protocol PUBLIC angio_protocol_messages angio::checkpoint angio::geometry angio::model cppzmq Threads::Threads PRIVATE CLI11::CLI11)
add_dependencies(angio_protocol angio_build_id)
target_include_directories(angio_protocol PRIVATE ${PROJECT_BINARY_DIR}/generated)
set_source_files_properties(trace.cpp PROPERTIES OBJECT_DEPENDS ${ANGIO_BUILD_ID_HEADER})
add_library(angio::protocol ALIAS angio_protocol)

# angio-keygen: CurveZMQ key pairs for remote links (docs/protocol.md, "Security").
add_executable(angio-keygen keygen_main.cpp)
target_link_libraries(angio-keygen PRIVATE angio::protocol CLI11::CLI11)
