#pragma once
// stats.csv: one row per step 0 .. N (the final apply-only step has no solve, so no row).
#include <string>

#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/run_directory.hpp"

namespace angio::orchestrator {

// The row of one step: growth's statistics, the last solve's contraction, the Newton iterations
// of all the step's solves, and the step's timings. The progress line shows the same row.
StepStats step_stats(const StepResult& result, const StepTimings& timings);

class StatsObserver final : public RunObserver {
 public:
  explicit StatsObserver(const std::string& path) : table_(path) {}
  void step_completed(const StepResult& result, const StepTimings& timings) override;

 private:
  StatsTable table_;
};

}  // namespace angio::orchestrator
