#pragma once
// Which coupling scheme a run uses, and the one place its settings are read from the config.
#include <memory>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/coupling/coupling_scheme.hpp"

namespace angio::orchestrator {

// MechanicsSolves per growth step (at least 1). Read here and nowhere else: the setting lives in
// the mechanics section today and is meant to move to a run/coupling section, which should then
// change only this function.
std::uint32_t solves_per_step(const RunConfig& config);

// Today every run uses the serial lockstep; a config key choosing another scheme would go here.
// step_times: t_1 .. t_N (days), as step_times(config.run) gives them.
std::unique_ptr<CouplingScheme> make_coupling_scheme(const RunConfig& config,
                                                     std::vector<double> step_times);

}  // namespace angio::orchestrator
