#include "orchestrator/session/session.hpp"

#include <chrono>
#include <filesystem>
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
#include "orchestrator/session/run_resumption.hpp"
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
  // `resume`: null for a new run, else the checkpoint it continues from (outlives the session).
  Session(const RunConfig& config, const SessionOptions& options,
          const std::vector<RunObserver*>& extra_observers, const ResumePoint* resume);
  int run();

 private:
  void register_observers(const SessionOptions& options, const std::vector<RunObserver*>& extra);
  void own(std::unique_ptr<RunObserver> observer);
  template <typename Hook>
  void notify(const Hook& hook) {
    for (RunObserver* observer : observers_) hook(*observer);
  }
  RunStart start_record() const;
  void open_or_reopen();
  Ending couple();
  Ending interrupted() const;
  void stop_services(Ending& ending);
  void finish(RunOutcome& result);
  void start_and_init();
  void restore();
  RunOutcome outcome(const Ending& ending) const;

  void step_started(const Step& step) override;
  bool needs_network(const Step& step) override;
  void step_completed(const StepResult& result) override;

  const RunConfig& config_;
  const ResumePoint* resume_;
  geometry::HexMesh mesh_;
  RunDirectory run_dir_;
  std::string run_id_;
  std::vector<double> times_;
  Services services_;
  std::unique_ptr<CouplingScheme> scheme_;
  std::vector<std::unique_ptr<RunObserver>> outputs_;  // the built-in observers
  std::vector<RunObserver*> observers_;                // all of them, in notification order
  CheckpointObserver* checkpoints_ = nullptr;          // also written on a signal
  bool stopped_at_step_end_ = false;                   // a signal waited for the step to end
  FrameObserver* frames_ = nullptr;                    // where a frame's network goes
  SteadyClock::time_point started_ = SteadyClock::now();
  // Where the current step began: the clock and each service's totals.
  SteadyClock::time_point step_began_;
  ServiceTime growth_before_, mechanics_before_;
};

Session::Session(const RunConfig& config, const SessionOptions& options,
                 const std::vector<RunObserver*>& extra_observers, const ResumePoint* resume)
    : config_(config),
      resume_(resume),
      mesh_(make_domain_mesh(config.domain)),
      run_dir_(resume ? RunDirectory::reopen(resume->final_dir)
                      : RunDirectory::create(config.run.output_dir)),
      run_id_(resume ? resume->run_id : make_run_id(config)),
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
  auto frames = std::make_unique<FrameObserver>(run_dir_.path(), mesh_, config_.growth.vessel_radius(),
                                                config_.run.output_interval,
                                                static_cast<std::uint32_t>(times_.size()));
  const FrameObserver& frame_count = *frames;
  frames_ = frames.get();
  own(std::move(frames));
  // stats.csv before the checkpoints: a step's row is on disk before its checkpoint is, so a run
  // killed between the two resumes with every row up to its checkpoint (the other order lost
  // the last row when a kill landed between them).
  own(std::make_unique<StatsObserver>(run_dir_.file("stats.csv"), config_.probe_set));
  auto checkpoints = std::make_unique<CheckpointObserver>(
      run_dir_.path(), config_.run.checkpoint_interval,
      [this](Origin service, std::uint32_t step) { return services_.checkpoint(service, step); },
      [this] { return services_.trace_bytes(); }, [this] { frames_->flush(); });
  checkpoints_ = checkpoints.get();
  own(std::move(checkpoints));
  observers_.insert(observers_.end(), extra.begin(), extra.end());
  own(std::make_unique<RunRecordObserver>(run_dir_, config_, frame_count));
  own(std::make_unique<ProgressObserver>(options.progress, config_.probe_set, options.verbose));
}

void Session::own(std::unique_ptr<RunObserver> observer) {
  observers_.push_back(observer.get());
  outputs_.push_back(std::move(observer));
}

RunStart Session::start_record() const {
  return {run_id_, mesh_.element_count(), times_, run_dir_.path(), run_dir_.final_path()};
}

int Session::run() {
  Ending ending = couple();
  stop_services(ending);
  RunOutcome result = outcome(ending);
  finish(result);
  return result.exit_code;
}

// The trace's end record is written here: when it cannot be, the run has not completed.
void Session::stop_services(Ending& ending) {
  try {
    services_.stop(ending.code == kExitCompleted ? "run completed" : ending.reason, ending.cause);
  } catch (const std::exception& e) {
    if (ending.code != kExitFailed)
      ending = {"failed", std::string("while stopping the services: ") + e.what(), kExitFailed,
                FailureCause{Origin::kOrchestrator, FailureKind::kInternal}};
  }
}

// An observer that cannot finish (summary.json on a full disk, ...) fails the run: the observers
// after it hear of a failed run with that reason, and the run directory stays RUN.partial when it
// was the one that could not finish, so a folder never looks finished when it is not.
void Session::finish(RunOutcome& result) {
  for (RunObserver* observer : observers_) {
    try {
      observer->run_finished(result);
    } catch (const std::exception& e) {
      const std::string failed = std::string("the run's outputs could not be finished: ") + e.what();
      result.reason = result.status == "completed" ? failed : result.reason + "; then " + failed;
      result.status = "failed";
      result.exit_code = kExitFailed;
      if (!result.cause) result.cause = FailureCause{Origin::kOrchestrator, FailureKind::kInternal};
    }
  }
}

// A new run starts its trace and outputs; a resumed one cuts them back to the checkpoint and
// replays steps 0 .. k from the trace into the scheme and the observers.
void Session::open_or_reopen() {
  const RunStart start = start_record();
  if (!resume_) {
    if (config_.run.trace != "off") services_.open_trace(run_dir_.file("trace.pb"), run_id_);
    notify([&](RunObserver& o) { o.run_started(start); });
    return;
  }
  std::filesystem::create_directories(run_dir_.file("resumes"));
  services_.continue_trace(run_dir_.file("trace.pb"), resume_->checkpoint.trace_bytes,
                           run_dir_.file(resume_->handshake_trace), run_id_);
  notify([&](RunObserver& o) { o.run_resumed(start, resume_->checkpoint.step); });
  for (const RecordedStep& recorded : resume_->steps) {
    const StepResult result = recorded.result();
    scheme_->replay(result);
    services_.replayed_solves(result.step.index, result.solves);  // a slim trace refers to them next
    notify([&](RunObserver& o) { o.step_replayed(result); });
  }
}

// Runs the coupling and says how it ended; every failure is caught here, by its type.
Ending Session::couple() {
  try {
    open_or_reopen();
    start_and_init();
    if (resume_) restore();
    const InterruptsDeferred to_step_end;
    scheme_->run_from(services_, *this, resume_ ? resume_->checkpoint.step + 1 : 0);
    return {};
  } catch (const Interrupted&) {
    return interrupted();
  } catch (const RunFailure& e) {
    return {"failed", e.what(), kExitFailed, e.cause()};
  } catch (const std::exception& e) {
    // Our own failure (an output we could not write, ...), not a service's.
    return {"failed",
            "during step " + std::to_string(services_.last_step()) + ": " + e.what(),
            kExitFailed, FailureCause{Origin::kOrchestrator, FailureKind::kInternal}};
  }
}

// 75 when the folder holds a checkpoint --resume can go on from, 130 when it does not.
Ending Session::interrupted() const {
  const std::string signal = "stopped by signal " + std::to_string(interrupt_signal());
  const std::string where =
      stopped_at_step_end_ ? " after step " + std::to_string(services_.last_step())
                           : " during step " + std::to_string(services_.last_step()) + " (" +
                                 services_.last_request() + ")";
  if (list_checkpoints(run_dir_.path()).checkpoints.empty())
    return {"interrupted", signal + where + "; no checkpoint to resume from", kExitInterrupted,
            std::nullopt};
  return {"interrupted", signal + where + "; resume with: angio-run --resume " + run_dir_.final_path(),
          kExitResumable, std::nullopt};
}

// The resumed services get the checkpoint's states, and go on numbering where the trace stopped.
void Session::restore() {
  const std::uint32_t step = resume_->checkpoint.step;
  services_.restore(Origin::kGrowth, resume_->growth_state, step,
                    resume_->growth_numbering.last_request, resume_->growth_numbering.last_reply);
  services_.restore(Origin::kMechanics, resume_->mechanics_state, step,
                    resume_->mechanics_numbering.last_request,
                    resume_->mechanics_numbering.last_reply);
  services_.end_handshake();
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
  // A signal during the step took effect here: the services' states are this step's end.
  if (interrupt_requested() && result.step.kind != StepKind::kFinal) {
    stopped_at_step_end_ = true;
    if (config_.run.trace != "off") checkpoints_->write_on_signal(result.step);  // resume needs the trace
    throw Interrupted("interrupted after step " + std::to_string(result.step.index));
  }
}

}  // namespace

int run_session(const RunConfig& config, const SessionOptions& options) {
  return run_session(config, options, {});
}

int run_session(const RunConfig& config, const SessionOptions& options,
                const std::vector<RunObserver*>& extra_observers) {
  Session session(config, options, extra_observers, nullptr);
  return session.run();
}

int resume_session(const ResumePoint& point, const SessionOptions& options,
                   const std::vector<RunObserver*>& extra_observers) {
  Session session(point.config, options, extra_observers, &point);
  return session.run();
}

}  // namespace angio::orchestrator
