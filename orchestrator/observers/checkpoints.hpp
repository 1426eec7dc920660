#pragma once
// checkpoints/step_NNNN/{growth,mechanics}.{state,format}: every checkpoint_interval-th coupled
// step, after the step's solves, each service's opaque state as it answered a CheckpointRequest.
// The requests go through the session's calls (so they are traced and a failure is the service's).
#include <cstdint>
#include <functional>
#include <string>

#include "orchestrator/observers/run_observer.hpp"

namespace angio::orchestrator {

// Asks one service (kGrowth or kMechanics) for its state at `step`.
using StateRequest = std::function<v1::CheckpointReply(Origin service, std::uint32_t step)>;

class CheckpointObserver final : public RunObserver {
 public:
  // interval 0 = never.
  CheckpointObserver(std::string run_dir, std::uint32_t interval, StateRequest request)
      : run_dir_(std::move(run_dir)), interval_(interval), request_(std::move(request)) {}
  void step_completed(const StepResult& result, const StepTimings&) override;

 private:
  std::string run_dir_;
  std::uint32_t interval_;
  StateRequest request_;
};

}  // namespace angio::orchestrator
