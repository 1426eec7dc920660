# tests of mechanics
angio_add_test(mechanics_material_tests SOURCES materials_test.cpp LIBS angio::mechanics)
angio_add_test(mechanics_fe_tests SOURCES fe_test.cpp LIBS angio::mechanics angio::checkpoint)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/active_stress.cmake)
endif()
angio_add_test(mechanics_lac_tests SOURCES lac_test.cpp LIBS angio::mechanics_field)
angio_add_test(mechanics_split_tests SOURCES split_active_stress_test.cpp LIBS angio::mechanics_field OpenMP::OpenMP_CXX)
angio_add_test(mechanics_service_tests SOURCES handler_test.cpp parameters_consumed_test.cpp time_scheme_test.cpp stability_test.cpp LIBS angio::mechanics_service)
# The reference-code profile's image rule and fan (symmetry_sources.hpp).
angio_add_test(released_code_image_tests SOURCES released_code_images_test.cpp LIBS angio::active_stress)
