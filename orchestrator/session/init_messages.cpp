#include "orchestrator/session/init_messages.hpp"

#include <stdexcept>

#include "protocol/mesh_codec.hpp"

namespace angio::orchestrator {

geometry::HexMesh make_domain_mesh(const DomainSection& domain) {
  if (domain.mesh) return *domain.mesh;  // load_config read the file or built the box
  return geometry::make_box_mesh(geometry::Vec3::Zero(),
                                 geometry::Vec3(domain.size[0], domain.size[1], domain.size[2]),
                                 domain.divisions);
}

std::vector<v1::BoundaryCondition> boundary_conditions(const DomainSection& domain) {
  std::vector<v1::BoundaryCondition> out;
  for (const auto& [face, kind] : domain.faces) {
    v1::BoundaryCondition bc;
    bc.set_face_set(face);
    bc.set_kind(kind);
    if (kind == v1::DISPLACED)
      for (double v : domain.displacement.at(face)) bc.add_displacement(v);
    out.push_back(bc);
  }
  return out;
}

std::vector<v1::SymmetryPlane> symmetry_planes(const DomainSection& domain,
                                               const geometry::HexMesh& mesh) {
  std::vector<v1::SymmetryPlane> out;
  std::vector<geometry::Plane> planes;
  for (const auto& [face, kind] : domain.faces) {
    if (kind != v1::SYMMETRY) continue;
    const geometry::FaceSet* set = mesh.find_face_set(face);
    const auto p = set ? geometry::face_set_plane(mesh, *set) : std::nullopt;
    if (!p) throw std::invalid_argument("symmetry face '" + face + "' is not a plane");
    bool seen = false;  // face sets on one plane give one mirror plane
    for (const auto& q : planes) seen = seen || geometry::same_plane(q, *p);
    if (seen) continue;
    planes.push_back(*p);
    v1::SymmetryPlane plane;
    if (set->normal_axis >= 0) {
      plane.set_axis(static_cast<std::uint32_t>(set->normal_axis));
      plane.set_coordinate(set->plane_coordinate);
    } else {  // a plane of any orientation
      for (int c = 0; c < 3; ++c) plane.add_normal(p->normal(c));
      plane.set_offset(p->offset);
    }
    out.push_back(plane);
  }
  return out;
}

namespace {
v1::Envelope common_init(const RunConfig& config, const geometry::HexMesh& mesh) {
  v1::Envelope envelope;
  v1::Init* init = envelope.mutable_init();
  *init->mutable_mesh() = protocol::to_proto(mesh);
  for (const auto& bc : boundary_conditions(config.domain)) *init->add_boundary() = bc;
  for (const auto& plane : symmetry_planes(config.domain, mesh)) *init->add_symmetry_planes() = plane;
  init->set_seed(config.run.seed);
  return envelope;
}
}  // namespace

v1::Envelope growth_init(const RunConfig& config, const geometry::HexMesh& mesh) {
  v1::Envelope envelope = common_init(config, mesh);
  v1::GrowthConfig* growth = envelope.mutable_init()->mutable_growth();
  *growth = config.growth;
  growth->set_config_yaml(physics_yaml(config));
  return envelope;
}

v1::Envelope mechanics_init(const RunConfig& config, const geometry::HexMesh& mesh) {
  v1::Envelope envelope = common_init(config, mesh);
  v1::MechanicsConfig* mechanics = envelope.mutable_init()->mutable_mechanics();
  *mechanics = config.mechanics;
  mechanics->set_config_yaml(physics_yaml(config));
  return envelope;
}

void check_init_reply(const v1::InitReply& reply, const geometry::HexMesh& mesh) {
  if (reply.node_count() != mesh.node_count() || reply.element_count() != mesh.element_count())
    throw std::runtime_error("its InitReply echoes " + std::to_string(reply.node_count()) +
                             " nodes / " + std::to_string(reply.element_count()) +
                             " elements, but the mesh sent has " +
                             std::to_string(mesh.node_count()) + " / " +
                             std::to_string(mesh.element_count()));
}

}  // namespace angio::orchestrator
