#pragma once
// Backend properties (OpenMM's platform properties): engine knobs that belong to one mechanics
// backend, not to the model. On the wire they are name/value text pairs
// (MechanicsConfig.backend_properties); the built-in backends declare theirs as an annotated
// message (FiniteStrainProperties), so defaults, ranges and docs come from the one home, and the
// orchestrator and the service read them with the same code.
#include <memory>
#include <string>
#include <vector>

#include "protocol/envelope.hpp"
#include "protocol/parameters.hpp"

namespace angio::protocol {

// The declaration of a built-in backend's properties: FiniteStrainProperties for finite_strain
// (also the default "") and small_strain; an empty declaration for none. nullptr for a backend
// that is not built in (a replacement service checks its own).
std::unique_ptr<pb::Message> builtin_backend_properties(const std::string& backend);

// Every field of `declared` as a property, sorted by name, with its current value.
std::vector<v1::BackendProperty> properties_of(const pb::Message& declared);

// Overlays `properties` on `declared` (which starts at its defaults) and validates the result:
// unknown names, repeated names, text that does not parse and values out of range, each at
// `path`.name.
std::vector<ParameterProblem> read_backend_properties(
    const google::protobuf::RepeatedPtrField<v1::BackendProperty>& properties, pb::Message& declared,
    const std::string& path);

}  // namespace angio::protocol
