#pragma once
// The run directory's own record: config.yaml (the resolved config) when the run starts;
// summary.json, FAILED/INTERRUPTED and the final name (RUN.partial -> RUN) when it ends. Register
// it after every observer that writes into the directory: finishing renames it.
//
// The summary's counts are growth's last report (RunOutcome::last_growth); the contraction and
// the Newton total are those of the steps this observer saw completed; last_step/last_request
// are those of the last request sent, which for a failed run is the one that failed.
#include <nlohmann/json.hpp>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/observers/frames.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/run_directory.hpp"

namespace angio::orchestrator {

class RunRecordObserver final : public RunObserver {
 public:
  RunRecordObserver(RunDirectory& run_dir, const RunConfig& config, const FrameObserver& frames)
      : run_dir_(run_dir), config_(config), frames_(frames) {}
  void run_started(const RunStart& start) override;
  // config.yaml stays as the interrupted run wrote it (the resumption checked it is unchanged).
  void run_resumed(const RunStart& start, std::uint32_t checkpoint_step) override;
  void step_replayed(const StepResult& result) override { count(result); }
  void service_ready(const ServiceReady& service) override;
  void step_completed(const StepResult& result, const StepTimings&) override { count(result); }
  void run_finished(const RunOutcome& outcome) override;

 private:
  nlohmann::json summary(const RunOutcome& outcome) const;
  nlohmann::json probe_values() const;
  void count(const StepResult& result);

  RunDirectory& run_dir_;
  const RunConfig& config_;
  const FrameObserver& frames_;
  std::string run_id_;
  std::vector<double> step_times_;
  nlohmann::json services_ = nlohmann::json::object();
  std::vector<double> last_probes_;  // on the last solve's displacement
  std::uint64_t newton_total_ = 0;
};

}  // namespace angio::orchestrator
