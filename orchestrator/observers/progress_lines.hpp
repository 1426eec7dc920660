#pragma once
// What angio-run says on stderr while it runs: the opening line, the services it started, one line
// (or JSON event) per step 0 .. N, and how the run ended. A failure is printed in every progress
// mode, quiet included: it is the one line a user must see.
#include <chrono>
#include <memory>
#include <string>

#include "geometry/probes.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/progress.hpp"

namespace angio::orchestrator {

class ProgressObserver final : public RunObserver {
 public:
  // verbose: in text mode, a line per mechanics solve under its step's line.
  ProgressObserver(ProgressMode mode, std::shared_ptr<const geometry::ProbeSet> probes, bool verbose = false)
      : progress_(mode), probes_(std::move(probes)), verbose_(verbose) {}
  void run_started(const RunStart& start) override;
  void run_resumed(const RunStart& start, std::uint32_t checkpoint_step) override;
  void service_started(const ServiceStart& service) override;
  void step_completed(const StepResult& result, const StepTimings& timings) override;
  void run_finished(const RunOutcome& outcome) override;

 private:
  // The remaining steps at the pace since step 0 (since the resume); < 0 (unknown) before the
  // first step timed.
  double eta_seconds(std::uint32_t step) const;

  void print_solves(const StepResult& result) const;

  Progress progress_;
  std::shared_ptr<const geometry::ProbeSet> probes_;
  bool verbose_ = false;
  std::uint32_t steps_ = 0;  // N
  std::string final_dir_;
  std::uint32_t paced_from_ = 0;  // 0, or the checkpoint step of a resumed run
  std::chrono::steady_clock::time_point paced_since_;
};

}  // namespace angio::orchestrator
