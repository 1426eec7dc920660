#pragma once
// The model's default parameters as protocol messages. The values are not written here: each
// comes from its field's ParameterSpec in messages.proto (protocol/parameters.hpp), so a default
// has one home. The orchestrator overlays the user's YAML on these; tests start from them.
#include "protocol/envelope.hpp"

namespace angio::protocol {

v1::GrowthCurve default_growth_curve();
v1::DensityScale default_density_scale();
v1::GrowthConfig default_growth_config();
v1::MechanicsConfig default_mechanics_config();

}  // namespace angio::protocol
