# The Python package angiocosim (python/angiocosim: the trace reader) with the protocol's message
# classes generated from the same .proto files as the C++ ones, assembled in build/python:
#   PYTHONPATH=build/python python3 -c "import angiocosim.trace"
set(py_out ${PROJECT_BINARY_DIR}/python)
set(protos angiocosim/v1/parameter_options.proto angiocosim/v1/messages.proto)
set(generated ${py_out}/angiocosim/v1/parameter_options_pb2.py ${py_out}/angiocosim/v1/messages_pb2.py)
list(TRANSFORM protos PREPEND ${PROJECT_SOURCE_DIR}/protocol/ OUTPUT_VARIABLE proto_files)
add_custom_command(OUTPUT ${generated} ${py_out}/angiocosim/v1/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py_out}/angiocosim/v1
  COMMAND protobuf::protoc --python_out=${py_out} -I ${PROJECT_SOURCE_DIR}/protocol ${protos}
  COMMAND ${CMAKE_COMMAND} -E touch ${py_out}/angiocosim/v1/__init__.py
  DEPENDS ${proto_files}
  COMMENT "Python message classes of protocol v1")
set(copied)
foreach(f __init__.py trace.py run.py)
  add_custom_command(OUTPUT ${py_out}/angiocosim/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/angiocosim/${f} ${py_out}/angiocosim/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/angiocosim/${f})
  list(APPEND copied ${py_out}/angiocosim/${f})
endforeach()
add_custom_target(angio_python ALL DEPENDS ${generated} ${copied})
