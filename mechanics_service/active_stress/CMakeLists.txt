# Active sprout stress field (Eq. 8-9): owned by the active-stress work; see the header.
add_library(angio_active_stress sprout_stress_field.cpp)
target_include_directories(angio_active_stress PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_active_stress PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
add_library(angio::active_stress ALIAS angio_active_stress)
