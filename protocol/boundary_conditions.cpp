#include "protocol/boundary_conditions.hpp"

#include <cmath>
#include <map>
#include <string>

#include "protocol/envelope.hpp"

namespace angio::protocol {

void check_boundary_conditions(const google::protobuf::RepeatedPtrField<v1::BoundaryCondition>& list) {
  std::map<std::string, bool> free_by_face;
  for (const auto& bc : list) {
    const std::string where = "init.boundary['" + bc.face_set() + "']";
    if (bc.kind() != v1::FREE && bc.kind() != v1::SYMMETRY && bc.kind() != v1::FIXED && bc.kind() != v1::DISPLACED)
      throw ProtocolError(v1::INVALID_ARGUMENT, where + ".kind: FREE, SYMMETRY, FIXED or DISPLACED");
    const bool displaced = bc.kind() == v1::DISPLACED;
    if (displaced && (bc.displacement_size() != 3 || !std::isfinite(bc.displacement(0)) ||
                      !std::isfinite(bc.displacement(1)) || !std::isfinite(bc.displacement(2))))
      throw ProtocolError(v1::INVALID_ARGUMENT, where + ".displacement: DISPLACED needs 3 finite values (µm)");
    if (!displaced && bc.displacement_size() != 0)
      throw ProtocolError(v1::INVALID_ARGUMENT, where + ".displacement: only a DISPLACED face has one");
    const bool free = bc.kind() == v1::FREE;
    const auto [it, fresh] = free_by_face.emplace(bc.face_set(), free);
    if (!fresh && it->second != free) throw ProtocolError(v1::INVALID_ARGUMENT, where + ": FREE and constrained at once");
  }
}

}  // namespace angio::protocol
