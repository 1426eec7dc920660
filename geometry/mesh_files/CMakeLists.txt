# Meshes from files: FEBio .feb (XML through Debian's tinyxml2) and gmsh .msh 4.1 (a reader of
# our own: the format is line-oriented and small; gmsh's library would bring OpenCASCADE along).
add_library(angio_mesh_files raw_mesh.cpp feb_reader.cpp msh_reader.cpp)
target_include_directories(angio_mesh_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(angio_mesh_files PUBLIC angio::geometry PRIVATE tinyxml2::tinyxml2)
add_library(angio::mesh_files ALIAS angio_mesh_files)
