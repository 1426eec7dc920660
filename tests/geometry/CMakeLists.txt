angio_add_test(geometry_tests SOURCES hex8_test.cpp hex_mesh_test.cpp density_scale_test.cpp growth_schedule_test.cpp point_locator_test.cpp
               LIBS angio::geometry angio::model)
