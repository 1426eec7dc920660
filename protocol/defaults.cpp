#include "protocol/defaults.hpp"

#include "protocol/parameters.hpp"

namespace angio::protocol {

v1::GrowthCurve default_growth_curve() { return with_defaults<v1::GrowthCurve>(); }
v1::DensityScale default_density_scale() { return with_defaults<v1::DensityScale>(); }
v1::GrowthConfig default_growth_config() { return with_defaults<v1::GrowthConfig>(); }
v1::MechanicsConfig default_mechanics_config() { return with_defaults<v1::MechanicsConfig>(); }

}  // namespace angio::protocol
