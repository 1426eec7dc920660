#pragma once
// stats.csv: one row per step 0 .. N (the final apply-only step has no solve, so no row).
#include <optional>
#include <string>

#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/run_directory.hpp"

namespace angio::orchestrator {

// The row of one step: growth's statistics, the last solve's contraction, the Newton iterations
// of all the step's solves, and the step's timings. The progress line shows the same row.
StepStats step_stats(const StepResult& result, const StepTimings& timings);

// A new run starts the table; a resumed one keeps the rows of steps 0 .. k (their timings are
// those measured then) and appends.
class StatsObserver final : public RunObserver {
 public:
  explicit StatsObserver(std::string path) : path_(std::move(path)) {}
  void run_started(const RunStart&) override { table_.emplace(path_); }
  void run_resumed(const RunStart&, std::uint32_t checkpoint_step) override {
    table_.emplace(StatsTable::continue_after(path_, checkpoint_step));
  }
  void step_completed(const StepResult& result, const StepTimings& timings) override;

 private:
  std::string path_;
  std::optional<StatsTable> table_;
};

}  // namespace angio::orchestrator
