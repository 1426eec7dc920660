#include "orchestrator/session/session.hpp"

#include <chrono>
#include <memory>
#include <optional>

#include "orchestrator/coupling/scheme_choice.hpp"
#include "orchestrator/observers/checkpoints.hpp"
#include "orchestrator/observers/frames.hpp"
#include "orchestrator/observers/progress_lines.hpp"
#include "orchestrator/observers/run_record.hpp"
#include "orchestrator/observers/stats.hpp"
#include "orchestrator/output/run_directory.hpp"
#include "orchestrator/session/init_messages.hpp"
#include "orchestrator/session/services.hpp"
#include "orchestrator/supervision/interrupt.hpp"

namespace angio::orchestrator {
namespace {

using SteadyClock = std::chrono::steady_clock;

double since(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

// How the coupling ended, before the services are stopped and the observers told.
struct Ending {
  std::string status = "completed";
  std::string reason;
  int code = kExitCompleted;
  std::optional<FailureCause> cause;
};

class Session final : private StepListener {
 public:
  Session(const RunConfig& config, const SessionOptions& options,
          const std::vector<RunObserver*>& extra_observers);
  int run();

 private:
  void register_observers(const SessionOptions& options, const std::vector<RunObserver*>& extra);
  void own(std::unique_ptr<RunObserver> observer);
  template <typename Hook>
  void notify(const Hook& hook) {
    for (RunObserver* observer : observers_) hook(*observer);
  }
  RunStart start_record() const;
  Ending couple();
  void start_and_init();
  RunOutcome outcome(const Ending& ending) const;

  void step_started(const Step& step) override;
  bool needs_network(const Step& step) override;
  void step_completed(const StepResult& result) override;

  const RunConfig& config_;
  geometry::HexMesh mesh_;
  RunDirectory run_dir_;
  std::string run_id_;
  std::vector<double> times_;
  Services services_;
  std::unique_ptr<CouplingScheme> scheme_;
  std::vector<std::unique_ptr<RunObserver>> outputs_;  // the built-in observers
  std::vector<RunObserver*> observers_;                // all of them, in notification order
  const FrameObserver* frames_ = nullptr;              // where a frame's network goes
  SteadyClock::time_point started_ = SteadyClock::now();
  // Where the current step began: the clock and each service's totals.
  SteadyClock::time_point step_began_;
  ServiceTime growth_before_, mechanics_before_;
};

Session::Session(const RunConfig& config, const SessionOptions& options,
                 const std::vector<RunObserver*>& extra_observers)
    : config_(config),
      mesh_(make_domain_mesh(config.domain)),
      run_dir_(RunDirectory::create(config.run.output_dir)),
      run_id_(make_run_id(config)),
      times_(step_times(config.run)),
      services_(config, mesh_, run_dir_.path()),
      scheme_(make_coupling_scheme(config, times_)) {
  register_observers(options, extra_observers);
}

// The per-step outputs first; then the caller's observers; then the run directory's record,
// whose finish renames the directory, so nothing may write into it afterwards; the progress
// lines last, so the terminal's final word comes after the directory has its final name.
void Session::register_observers(const SessionOptions& options,
                                 const std::vector<RunObserver*>& extra) {
  auto frames = std::make_unique<FrameObserver>(run_dir_.path(), mesh_, config_.run.output_interval,
                                                static_cast<std::uint32_t>(times_.size()));
  const FrameObserver& frame_count = *frames;
  frames_ = frames.get();
  own(std::move(frames));
  own(std::make_unique<CheckpointObserver>(
      run_dir_.path(), config_.run.checkpoint_interval,
      [this](Origin service, std::uint32_t step) { return services_.checkpoint(service, step); }));
  own(std::make_unique<StatsObserver>(run_dir_.file("stats.csv")));
  observers_.insert(observers_.end(), extra.begin(), extra.end());
  own(std::make_unique<RunRecordObserver>(run_dir_, config_, frame_count));
  own(std::make_unique<ProgressObserver>(options.progress));
}

void Session::own(std::unique_ptr<RunObserver> observer) {
  observers_.push_back(observer.get());
  outputs_.push_back(std::move(observer));
}

RunStart Session::start_record() const {
  return {run_id_, mesh_.element_count(), times_, run_dir_.path(), run_dir_.final_path()};
}

int Session::run() {
  services_.open_trace(run_dir_.file("trace.pb"), run_id_);
  const RunStart start = start_record();
  notify([&](RunObserver& o) { o.run_started(start); });
  const Ending ending = couple();
  services_.stop(ending.code == kExitCompleted ? "run completed" : ending.reason, ending.cause);
  const RunOutcome result = outcome(ending);
  notify([&](RunObserver& o) { o.run_finished(result); });
  return ending.code;
}

// Runs the coupling and says how it ended; every failure is caught here, by its type.
Ending Session::couple() {
  const auto during = [this] {
    return " during step " + std::to_string(services_.last_step()) + " (" +
           services_.last_request() + ")";
  };
  try {
    start_and_init();
    scheme_->run(services_, *this);
    return {};
  } catch (const Interrupted&) {
    return {"interrupted", "stopped by signal " + std::to_string(interrupt_signal()) + during(),
            kExitInterrupted, std::nullopt};
  } catch (const RunFailure& e) {
    return {"failed", e.what(), kExitFailed, e.cause()};
  } catch (const std::exception& e) {
    // Our own failure (an output we could not write, ...), not a service's.
    return {"failed",
            "during step " + std::to_string(services_.last_step()) + ": " + e.what(),
            kExitFailed, FailureCause{Origin::kOrchestrator, FailureKind::kInternal}};
  }
}

void Session::start_and_init() {
  services_.start(run_id_, [this](const ServiceStart& service) {
    notify([&](RunObserver& o) { o.service_started(service); });
  });
  for (Origin service : {Origin::kGrowth, Origin::kMechanics}) {
    v1::Envelope init = service == Origin::kGrowth ? growth_init(config_, mesh_)
                                                   : mechanics_init(config_, mesh_);
    const v1::InitReply reply = services_.init(service, std::move(init));
    const ServiceReady ready{origin_name(service), reply, services_.endpoint(service)};
    notify([&](RunObserver& o) { o.service_ready(ready); });
  }
}

RunOutcome Session::outcome(const Ending& ending) const {
  RunOutcome o;
  o.status = ending.status;
  o.reason = ending.reason;
  o.exit_code = ending.code;
  o.cause = ending.cause;
  o.last_step = services_.last_step();
  o.last_request = services_.last_request();
  o.last_growth = services_.last_growth();
  o.growth = services_.time(Origin::kGrowth);
  o.mechanics = services_.time(Origin::kMechanics);
  o.wall = since(started_);
  return o;
}

void Session::step_started(const Step&) {
  step_began_ = SteadyClock::now();
  growth_before_ = services_.time(Origin::kGrowth);
  mechanics_before_ = services_.time(Origin::kMechanics);
}

// Every observer is asked (no short cut), so each one can rely on hearing of every step.
bool Session::needs_network(const Step& step) {
  bool needed = false;
  for (const RunObserver* observer : observers_) needed = observer->needs_network(step) || needed;
  // A network the frame writer will store is recorded in the trace as a reference to its file.
  services_.expect_network_frame(frames_->needs_network(step) ? frames_->writer().next_vessel_file() : "");
  return needed;
}

// The step's timings cover its own requests only: the outputs written after it (and the
// checkpoints they request) are not part of the step.
void Session::step_completed(const StepResult& result) {
  const auto spent = [](ServiceTime now, ServiceTime before) {
    return ServiceTime{now.compute - before.compute, now.wait - before.wait};
  };
  const StepTimings timings{spent(services_.time(Origin::kGrowth), growth_before_),
                            spent(services_.time(Origin::kMechanics), mechanics_before_),
                            since(step_began_)};
  notify([&](RunObserver& o) { o.step_completed(result, timings); });
}

}  // namespace

int run_session(const RunConfig& config, const SessionOptions& options) {
  return run_session(config, options, {});
}

int run_session(const RunConfig& config, const SessionOptions& options,
                const std::vector<RunObserver*>& extra_observers) {
  Session session(config, options, extra_observers);
  return session.run();
}

}  // namespace angio::orchestrator
