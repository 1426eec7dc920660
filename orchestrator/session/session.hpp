#pragma once
// One run from start to finish (docs/orchestrator.md#loop). The session is the driver: it starts
// the two services (session/services.*), hands them to the coupling scheme the config asks for
// (coupling/), and tells its observers (observers/) what happened; it writes no output itself.
//   run_started -> start and Init both services -> scheme: steps 0 .. N+1 -> stop both services
//   -> run_finished (always)
// Every request and reply goes into trace.pb as it passes. Exit codes: 0 completed, 3 failed
// (a service died, hung, errored or broke the protocol, or an output could not be written),
// 75 interrupted (SIGINT/SIGTERM) with a checkpoint to resume from, 130 interrupted without one.
//
// A signal during the steps stops the run at the end of the step under way, with a checkpoint
// of that step (observers/checkpoints.hpp). resume_session() continues a run from a checkpoint
// (session/run_resumption.hpp): the folder is reopened at that step and the steps after it run
// as they would have.
#include <string>
#include <vector>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/progress.hpp"

namespace angio::orchestrator {

inline constexpr int kExitCompleted = 0;
inline constexpr int kExitConfigError = 2;
inline constexpr int kExitFailed = 3;
inline constexpr int kExitInterrupted = 130;
inline constexpr int kExitResumable = 75;  // EX_TEMPFAIL: interrupted, --resume goes on

struct SessionOptions {
  ProgressMode progress = ProgressMode::kText;
  bool verbose = false;  // text progress: also one line per mechanics solve
};

// Runs the whole simulation. The run directory is created here (after validation), so a config
// error never leaves one behind. Throws std::runtime_error only when the run directory cannot be
// created; every later failure is recorded in the run directory and returned as an exit code.
int run_session(const RunConfig& config, const SessionOptions& options);

// The same, with more observers. They are notified after the built-in outputs (frames,
// stats.csv, checkpoints) and before the run directory is finished (summary.json, the rename)
// and the progress lines; they must outlive the call.
int run_session(const RunConfig& config, const SessionOptions& options,
                const std::vector<RunObserver*>& extra_observers);

struct ResumePoint;  // session/run_resumption.hpp
// Continues the run prepare_resume() found, from its checkpoint; the same exit codes.
int resume_session(const ResumePoint& point, const SessionOptions& options,
                   const std::vector<RunObserver*>& extra_observers = {});

}  // namespace angio::orchestrator
