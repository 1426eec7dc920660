#pragma once
// The handshake content both services get from one resolved config: the same mesh, the same
// boundary kinds and symmetry planes, the same seed, and each its own typed section (with the
// one shared density scale already copied into both by load_config).
#include "geometry/hex_mesh.hpp"
#include "orchestrator/config/run_config.hpp"

namespace angio::orchestrator {

geometry::HexMesh make_domain_mesh(const DomainSection& domain);

// Every face with its kind, in the face-set order of the mesh.
std::vector<v1::BoundaryCondition> boundary_conditions(const DomainSection& domain);
// One plane per SYMMETRY face (the mirror planes of the sprout images, model.md §4).
std::vector<v1::SymmetryPlane> symmetry_planes(const DomainSection& domain,
                                               const geometry::HexMesh& mesh);

v1::Envelope growth_init(const RunConfig& config, const geometry::HexMesh& mesh);
v1::Envelope mechanics_init(const RunConfig& config, const geometry::HexMesh& mesh);

// Checks an InitReply against what was sent; throws std::runtime_error naming the mismatch.
void check_init_reply(const v1::InitReply& reply, const geometry::HexMesh& mesh);

}  // namespace angio::orchestrator
