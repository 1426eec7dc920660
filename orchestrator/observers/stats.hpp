#pragma once
// stats.csv: one row per step 0 .. N (the final apply-only step has no solve, so no row).
#include <memory>
#include <optional>
#include <string>

#include "geometry/probes.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/run_directory.hpp"

namespace angio::orchestrator {

// The row of one step: growth's statistics, the probes on the last solve's displacement, the
// Newton iterations of all the step's solves, and the step's timings. The progress line shows
// the same row. A step without a solve (kFinal) has its probes at 0.
StepStats step_stats(const StepResult& result, const StepTimings& timings, const geometry::ProbeSet& probes);

// A new run starts the table; a resumed one keeps the rows of steps 0 .. k (their timings are
// those measured then) and appends.
class StatsObserver final : public RunObserver {
 public:
  StatsObserver(std::string path, std::shared_ptr<const geometry::ProbeSet> probes)
      : path_(std::move(path)), probes_(std::move(probes)) {}
  void run_started(const RunStart&) override { table_.emplace(path_, probes_->columns()); }
  void run_resumed(const RunStart&, std::uint32_t checkpoint_step) override {
    table_.emplace(StatsTable::continue_after(path_, probes_->columns(), checkpoint_step));
  }
  void step_completed(const StepResult& result, const StepTimings& timings) override;

 private:
  std::string path_;
  std::shared_ptr<const geometry::ProbeSet> probes_;
  std::optional<StatsTable> table_;
};

}  // namespace angio::orchestrator
