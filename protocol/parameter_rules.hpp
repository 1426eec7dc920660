#pragma once
// Cross-field rules that one field's range cannot express (g0 + g1 > 0, min < max of a box, ...),
// keyed by message type. validate_parameters() applies them after the per-field checks, on both
// sides of the wire, so this is their only home.
#include <google/protobuf/message.h>

#include <string>
#include <vector>

#include "protocol/parameters.hpp"

namespace angio::protocol {

void apply_parameter_rules(const pb::Message& message, const std::string& path,
                           std::vector<ParameterProblem>& problems);

}  // namespace angio::protocol
