#include "orchestrator/observers/progress_lines.hpp"

#include <cstdio>

#include "orchestrator/observers/stats.hpp"

namespace angio::orchestrator {

void ProgressObserver::run_started(const RunStart& start) {
  steps_ = static_cast<std::uint32_t>(start.step_times.size());
  final_dir_ = start.final_dir;
  char intro[512];
  std::snprintf(intro, sizeof intro, "run %s: %zu elements, %u steps to day %g, writing %s",
                start.run_id.c_str(), start.elements, steps_,
                start.step_times.empty() ? 0.0 : start.step_times.back(), start.run_dir.c_str());
  progress_.note(intro);
}

void ProgressObserver::run_resumed(const RunStart& start, std::uint32_t checkpoint_step) {
  steps_ = static_cast<std::uint32_t>(start.step_times.size());
  final_dir_ = start.final_dir;
  paced_from_ = checkpoint_step;
  paced_since_ = std::chrono::steady_clock::now();
  progress_.event({{"event", "resumed"}, {"step", checkpoint_step}, {"run_dir", start.run_dir}});
  progress_.note("run " + start.run_id + ": resuming " + start.run_dir + " after step " +
                 std::to_string(checkpoint_step) + " of " + std::to_string(steps_));
}

void ProgressObserver::service_started(const ServiceStart& service) {
  nlohmann::json info{{"event", "started"}, {"service", service.service}};
  if (service.pid) info["pid"] = *service.pid;
  else info["endpoint"] = service.endpoint;
  progress_.event(info);
}

void ProgressObserver::step_completed(const StepResult& result, const StepTimings& timings) {
  if (result.step.kind == StepKind::kFinal) return;
  if (result.step.index == 0) paced_since_ = std::chrono::steady_clock::now();
  progress_.step(step_stats(result, timings, *probes_), probes_->columns(), steps_, eta_seconds(result.step.index));
  if (verbose_ && progress_.mode() == ProgressMode::kText) print_solves(result);
}

// One line per solve: what a coupling's debugger looks at first (iterations, the last relative
// residual, the linear solver, the σ_A approximation's measured error, fallbacks).
void ProgressObserver::print_solves(const StepResult& result) const {
  for (std::size_t i = 0; i < result.solves.size(); ++i) {
    const auto& r = result.solves[i].report();
    const double last = r.residual_norms_size() > 0 ? r.residual_norms(r.residual_norms_size() - 1) : 0.0;
    std::fprintf(stderr, "angio-run:   solve %zu: %u Newton iterations, %u cut-backs, |R|/|R0| %.1e%s, %s, %u sprouts, "
                 "sigma_A error %.1e%s\n", i + 1, r.newton_iterations(), r.cutbacks(), last,
                 r.roundoff_converged() ? " (roundoff floor)" : "", r.linear_solver().c_str(), r.sprouts(),
                 r.active_stress_linearisation_error(), r.exact_active_stress_fallback() ? ", exact sigma_A fallback" : "");
  }
}

double ProgressObserver::eta_seconds(std::uint32_t step) const {
  if (step <= paced_from_) return -1;
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - paced_since_).count();
  return since / (step - paced_from_) * (steps_ - step);
}

void ProgressObserver::run_finished(const RunOutcome& outcome) {
  progress_.event({{"event", "finished"},
                   {"status", outcome.status},
                   {"reason", outcome.reason},
                   {"run_dir", final_dir_}});
  if (outcome.status == "completed") {
    progress_.note("done in " + Progress::duration(outcome.wall) + ": " + final_dir_);
  } else {
    std::fprintf(stderr, "angio-run: %s\nangio-run: run directory %s marked %s\n",
                 outcome.reason.c_str(), final_dir_.c_str(), outcome.status.c_str());
  }
}

}  // namespace angio::orchestrator
