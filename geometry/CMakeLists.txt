# The one piece of numerics both services need: the hex8 element and the shared mesh.
add_library(angio_geometry hex8.cpp hex_mesh.cpp point_locator.cpp probes.cpp)
target_include_directories(angio_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_geometry PUBLIC Eigen3::Eigen)
add_library(angio::geometry ALIAS angio_geometry)

add_subdirectory(mesh_files)
