# Active sprout stress field (Eq. 8-9): owned by the active-stress work; see the header.
add_library(angio_active_stress sprout_stress_field.cpp symmetry_sources.cpp)
target_include_directories(angio_active_stress PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_active_stress PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
# The hot loop must vectorise: sqrt of sums of squares needs no errno, and masked (r → 0) lanes
# must be computable speculatively, so no FP-exception flags are promised. Neither option changes
# a single result bit (no reassociation, unlike -ffast-math).
target_compile_options(angio_active_stress PRIVATE -fno-math-errno -fno-trapping-math)
add_library(angio::active_stress ALIAS angio_active_stress)
