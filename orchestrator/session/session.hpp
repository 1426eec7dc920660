#pragma once
// The lockstep loop of model.md §6, driven over the protocol (docs/orchestrator.md#loop):
//   Init growth, Init mechanics
//   step 0:  GrowthStep [0, 0] (apply only: the seeded network, φ, ρ; frame 0)
//            MechanicsSolve(t = 0, no sprouts)                     — the initial no-load solve
//   step n:  GrowthStep [t_{n-1}, t_n] with the kinematics of the last solve
//            solves_per_step × MechanicsSolve(t_n, sprouts, φ, ρ)
//   step N+1: GrowthStep [t_N, t_N] with the last kinematics (apply only: the final network is
//            deformed too), last frame, then Shutdown both.
// Every request and reply goes into trace.pb as it passes. Exit codes: 0 completed, 3 failed
// (a service died, hung, errored or broke the protocol), 130 interrupted (SIGINT/SIGTERM).
#include <string>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/output/progress.hpp"

namespace angio::orchestrator {

inline constexpr int kExitCompleted = 0;
inline constexpr int kExitConfigError = 2;
inline constexpr int kExitFailed = 3;
inline constexpr int kExitInterrupted = 130;

struct SessionOptions {
  ProgressMode progress = ProgressMode::kText;
};

// Runs the whole simulation. The run directory is created here (after validation), so a config
// error never leaves one behind. Throws std::runtime_error only when the run directory cannot be
// created; every later failure is recorded in the run directory and returned as an exit code.
int run_session(const RunConfig& config, const SessionOptions& options);

}  // namespace angio::orchestrator
