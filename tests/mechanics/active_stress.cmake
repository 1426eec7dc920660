# Active sprout stress field tests (included from tests/mechanics/CMakeLists.txt).
angio_add_test(active_stress_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/active_stress_field_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/active_stress_index_test.cpp
  LIBS angio::active_stress OpenMP::OpenMP_CXX)
