#pragma once
// The model's default parameters (../shared/model.md) as protocol messages: the single source of
// the defaults. The orchestrator overlays the user's YAML on these; tests start from them.
#include <vector>

#include "protocol/envelope.hpp"

namespace angio::protocol {

v1::GrowthCurve default_growth_curve();
v1::DensityScale default_density_scale();
v1::GrowthConfig default_growth_config();
v1::MechanicsConfig default_mechanics_config();

// The published growth step sequence dt_n = 0.0637 exp(9.0957 / (n + 2.6073)) days, n = 1, 2, …,
// with the last step clipped to end exactly at t_end. Returns the step end times t_1 … t_N.
std::vector<double> published_step_times(double t_end);
// Fixed steps of dt, the last one clipped to t_end.
std::vector<double> fixed_step_times(double dt, double t_end);

}  // namespace angio::protocol
