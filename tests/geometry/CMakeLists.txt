angio_add_test(geometry_tests SOURCES hex8_test.cpp hex_mesh_test.cpp density_scale_test.cpp growth_schedule_test.cpp point_locator_test.cpp probes_test.cpp
               LIBS angio::geometry angio::model)
# The mesh-file readers, with a real gmsh file in data/ (its .geo beside it).
angio_add_test(mesh_file_tests SOURCES mesh_file_test.cpp LIBS angio::mesh_files)
target_compile_definitions(mesh_file_tests PRIVATE ANGIO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
