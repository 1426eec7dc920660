#pragma once
// checkpoints/step_NNNN/: the run's state after step NNNN, from which angio-run --resume goes on
// (docs/orchestrator.md#resume). Written every checkpoint_interval-th coupled step after the
// step's solves, and once more, for the last completed step, when a signal stops the run:
//
//   growth.state, mechanics.state     each service's CheckpointReply.state (a sealed blob)
//   growth.format, mechanics.format   its CheckpointReply.format ("angio-growth/2", ...)
//   checkpoint.json                   {step, trace_bytes, taken: "interval" | "signal"}
//
// trace_bytes is where trace.pb is cut when the run resumes from here: after the checkpoint's own
// requests for an interval checkpoint (an uninterrupted run has them too), before them for a
// signal one (it has not). A checkpoint is written into .step_NNNN.partial and renamed whole, so
// a folder named step_NNNN is complete. The requests go through the session's calls (so they are
// traced and a failure is the service's).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "orchestrator/observers/run_observer.hpp"

namespace angio::orchestrator {

// Asks one service (kGrowth or kMechanics) for its state at `step`.
using StateRequest = std::function<v1::CheckpointReply(Origin service, std::uint32_t step)>;
// The trace's size so far.
using TracePosition = std::function<std::uint64_t()>;

// One checkpoint folder as its checkpoint.json describes it (not yet checked further).
struct CheckpointRecord {
  std::uint32_t step = 0;
  std::uint64_t trace_bytes = 0;
  std::string taken;  // "interval" or "signal"
  std::string dir;
};

// The complete checkpoint folders of a run directory, latest step first. A folder whose
// checkpoint.json is missing or unreadable is listed with `problem` set instead.
struct CheckpointListing {
  std::vector<CheckpointRecord> checkpoints;
  std::vector<std::string> problems;  // "checkpoints/step_0004: no checkpoint.json", ...
};
CheckpointListing list_checkpoints(const std::string& run_dir);

class CheckpointObserver final : public RunObserver {
 public:
  // interval 0 = never (a signal still writes one). flush_outputs, called before each checkpoint,
  // puts on disk what the other observers still write in the background (the frames): a resumed
  // run keeps the outputs up to its checkpoint, so they must exist when the checkpoint does.
  CheckpointObserver(std::string run_dir, std::uint32_t interval, StateRequest request,
                     TracePosition trace_position, std::function<void()> flush_outputs = {})
      : run_dir_(std::move(run_dir)),
        interval_(interval),
        request_(std::move(request)),
        trace_position_(std::move(trace_position)),
        flush_outputs_(std::move(flush_outputs)) {}
  // Drops the checkpoints after step k (the interrupted run's, past the point it resumes from).
  void run_resumed(const RunStart&, std::uint32_t checkpoint_step) override;
  void step_completed(const StepResult& result, const StepTimings&) override;
  // A completed run keeps only its interval checkpoints: the folder is an uninterrupted run's.
  void run_finished(const RunOutcome& outcome) override;

  // The signal checkpoint of `step`, the last completed one (the services' states are at its end).
  // No-op when the step has one already or is the final apply-only step.
  void write_on_signal(const Step& step);

 private:
  void write(std::uint32_t step, const char* taken);

  std::string run_dir_;
  std::uint32_t interval_;
  StateRequest request_;
  TracePosition trace_position_;
  std::function<void()> flush_outputs_;
  std::uint32_t last_written_ = 0;
  bool any_written_ = false;
};

}  // namespace angio::orchestrator
