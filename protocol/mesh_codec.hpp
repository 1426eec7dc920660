#pragma once
// geometry::HexMesh <-> v1::Mesh, one to one. from_proto validates sizes and ids and throws
// ProtocolError(INVALID_ARGUMENT) naming the problem.
#include "geometry/hex_mesh.hpp"
#include "protocol/envelope.hpp"

namespace angio::protocol {

v1::Mesh to_proto(const geometry::HexMesh& mesh);
geometry::HexMesh from_proto(const v1::Mesh& mesh);

// Checks that a packed field has `per_item` values for each of `count` items.
void require_size(const char* field, int actual, std::size_t count, int per_item);

}  // namespace angio::protocol
