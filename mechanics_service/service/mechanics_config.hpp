#pragma once
// v1::MechanicsConfig (and the Init's boundary list) → the library's plain parameter structs,
// with range checks. Every failure is ProtocolError(INVALID_ARGUMENT, "mechanics.<field>: reason").
#include "mechanics_service/backend/mechanics_backend.hpp"
#include "protocol/envelope.hpp"

namespace angio::mechanics {

MechanicsParameters parameters_from_proto(const protocol::v1::MechanicsConfig& config);
// Face conditions from BoundaryCondition (FREE / SYMMETRY / FIXED) and mirror planes from
// SymmetryPlane, checked against the mesh's face sets.
MechanicsSetup setup_from_proto(const protocol::v1::Init& init);

}  // namespace angio::mechanics
