#include "orchestrator/coupling/scheme_choice.hpp"

#include <algorithm>

#include "orchestrator/coupling/serial_lockstep.hpp"

namespace angio::orchestrator {

std::uint32_t solves_per_step(const RunConfig& config) {
  return std::max<std::uint32_t>(1, config.coupling.solves_per_step());
}

std::unique_ptr<CouplingScheme> make_coupling_scheme(const RunConfig& config,
                                                     std::vector<double> step_times) {
  return std::make_unique<SerialLockstep>(std::move(step_times), solves_per_step(config));
}

}  // namespace angio::orchestrator
