# Mechanics service (issue 3). Sub-libraries, then the service library and executable.
add_subdirectory(active_stress)

# Pure FE library: materials, assembly, solvers, backends. No sockets, no protocol messages;
# checkpoints are protobuf state messages (angio::checkpoint, serialisation only).
add_library(angio_mechanics
  materials/neo_hookean.cpp
  materials/unit_sphere_rule.cpp
  materials/fibre_distribution.cpp
  materials/passive_mixture.cpp
  materials/maxwell_viscoelastic.cpp
  materials/first_piola.cpp
  fe/reference_element.cpp
  fe/dirichlet.cpp
  fe/finite_strain_assembly.cpp
  fe/element_tangent_kernel.cpp
  fe/linearised_active_stress.cpp
  fe/nodal_fields.cpp
  solver/reduced_tangent.cpp
  solver/linear_solver.cpp
  solver/newton_solver.cpp
  backend/gel_model.cpp
  backend/finite_strain_backend.cpp
  backend/small_strain_backend.cpp
  backend/no_mechanics_backend.cpp
  backend/mechanics_backend.cpp)
# The element tangent's clones (AVX-512, AVX2, SSE2) sum each entry in one order only if no clone
# fuses multiply-adds: bit-identical tangents on every x86-64 machine (element_tangent_kernel.hpp).
set_source_files_properties(fe/element_tangent_kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(angio_mechanics PUBLIC ${PROJECT_SOURCE_DIR})
# angio::active_stress for S(t) (active_stress_ramp), the field's one time ramp.
target_link_libraries(angio_mechanics PUBLIC angio::geometry angio::model angio::active_stress Eigen3::Eigen
  SuiteSparse::SuiteSparse OpenMP::OpenMP_CXX PRIVATE angio::checkpoint)
add_library(angio::mechanics ALIAS angio_mechanics)

# The production active-stress source (SproutStressField behind the ActiveStressSource interface).
add_library(angio_mechanics_field fe/sprout_field_source.cpp)
target_link_libraries(angio_mechanics_field PUBLIC angio_mechanics angio::active_stress)
add_library(angio::mechanics_field ALIAS angio_mechanics_field)

# Service layer: protocol messages ↔ library calls (no sockets here either), and the executable.
add_library(angio_mechanics_service service/mechanics_config.cpp service/mechanics_handler.cpp)
target_link_libraries(angio_mechanics_service PUBLIC angio_mechanics_field angio::protocol)
add_library(angio::mechanics_service ALIAS angio_mechanics_service)

add_executable(angio-mechanics service/main.cpp)
target_link_libraries(angio-mechanics PRIVATE angio_mechanics_service)
