# Model functions both services evaluate (one definition, so the two sides cannot drift).
add_library(angio_model density_scale.cpp growth_schedule.cpp)
target_include_directories(angio_model PUBLIC ${PROJECT_SOURCE_DIR})
add_library(angio::model ALIAS angio_model)
