#include "orchestrator/session/session.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>

#include "orchestrator/output/run_directory.hpp"
#include "orchestrator/session/frames.hpp"
#include "orchestrator/session/init_messages.hpp"
#include "orchestrator/supervision/interrupt.hpp"
#include "orchestrator/supervision/service_link.hpp"
#include "protocol/trace.hpp"

namespace angio::orchestrator {
namespace {

namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

double since(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

// A failed run: the message names the service, the step, the request and the cause.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A private folder for ipc sockets and endpoint files, removed when the run ends.
class SocketDir {
 public:
  SocketDir() {
    std::string tmpl = (fs::temp_directory_path() / "angio-run-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + tmpl);
    path_ = tmpl;
  }
  ~SocketDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct ServiceTotals {
  double compute = 0;
  double wait = 0;
};

class Session {
 public:
  Session(const RunConfig& config, const SessionOptions& options)
      : config_(config),
        progress_(options.progress),
        mesh_(make_domain_mesh(config.domain)),
        run_dir_(RunDirectory::create(config.run.output_dir)),
        run_id_(make_run_id(config)),
        times_(step_times(config.run)) {}

  int run();

 private:
  void start_services();
  v1::Envelope call(ServiceLink& link, v1::Envelope request, std::uint32_t step,
                    std::uint32_t iteration, ServiceTotals& totals);
  v1::GrowthReply grow(std::uint32_t step, double begin, double end, bool output);
  v1::MechanicsReply solve(std::uint32_t step, double time, const v1::GrowthReply& growth,
                           bool with_sprouts, StepStats& stats);
  void checkpoint(std::uint32_t step);
  // Per-step compute and wait time of each service, from the totals before the step.
  void split_times(StepStats& s, const ServiceTotals& growth_before,
                   const ServiceTotals& mechanics_before) const {
    s.growth_wait = growth_totals_.wait - growth_before.wait;
    s.growth_compute = growth_totals_.compute - growth_before.compute;
    s.mechanics_wait = mechanics_totals_.wait - mechanics_before.wait;
    s.mechanics_compute = mechanics_totals_.compute - mechanics_before.compute;
  }
  void record_step(StepStats& stats, const v1::GrowthReply& g, const v1::MechanicsReply& m,
                   SteadyClock::time_point started);
  nlohmann::json summary() const;
  void stop_services(const std::string& reason, const ServiceLink* failed);

  const RunConfig& config_;
  Progress progress_;
  geometry::HexMesh mesh_;
  RunDirectory run_dir_;
  std::string run_id_;
  std::vector<double> times_;
  SocketDir sockets_;
  zmq::context_t context_;
  std::unique_ptr<protocol::TraceWriter> trace_;
  std::unique_ptr<ServiceLink> growth_, mechanics_;
  std::unique_ptr<StatsTable> stats_;
  std::unique_ptr<FrameWriter> frames_;
  v1::Kinematics kinematics_;  // of the last solve, for the next GrowthStep
  bool have_kinematics_ = false;
  ServiceTotals growth_totals_, mechanics_totals_;
  std::uint32_t current_step_ = 0;
  std::string current_kind_ = "init";
  std::uint64_t newton_total_ = 0;
  v1::GrowthStatistics last_growth_stats_;
  v1::Contraction last_contraction_;
  nlohmann::json service_info_ = nlohmann::json::object();
  SteadyClock::time_point started_ = SteadyClock::now();
  double step_wall_sum_ = 0;
};

void Session::start_services() {
  growth_ = std::make_unique<ServiceLink>("growth", config_.growth_launch, run_dir_.path(),
                                          sockets_.path());
  mechanics_ = std::make_unique<ServiceLink>("mechanics", config_.mechanics_launch,
                                             run_dir_.path(), sockets_.path());
  for (ServiceLink* link : {growth_.get(), mechanics_.get()}) {
    link->spawn();
    nlohmann::json info{{"event", "started"}, {"service", link->name()}};
    if (link->child()) info["pid"] = link->child()->pid();
    else info["endpoint"] = link->endpoint();
    progress_.event(info);
  }
  for (ServiceLink* link : {growth_.get(), mechanics_.get()}) {
    link->connect(context_, run_id_);
    link->client().set_observer([this](const protocol::WireEvent& e) {
      trace_->write(e.channel, e.direction, *e.envelope, e.wire_bytes, e.sent_unix,
                    e.received_unix);
    });
    // Either service dying ends the run, whichever one we are waiting for.
    link->client().set_wait_hook([this] {
      growth_->check_alive();
      mechanics_->check_alive();
    });
  }
}

v1::Envelope Session::call(ServiceLink& link, v1::Envelope request, std::uint32_t step,
                           std::uint32_t iteration, ServiceTotals& totals) {
  current_step_ = step;
  current_kind_ = protocol::body_kind(request);
  const std::string where = " during step " + std::to_string(step) + " (" + current_kind_ + ")";
  try {
    link.check_alive();
    v1::Envelope reply = link.client().call(std::move(request), step, iteration);
    totals.wait += link.client().last_wait_seconds();
    totals.compute += link.client().last_remote_compute_seconds();
    return reply;
  } catch (const Interrupted&) {
    throw;
  } catch (const ServiceFailure& e) {
    if (interrupt_requested()) throw Interrupted("interrupted");
    ServiceLink& dead = e.service() == growth_->name() ? *growth_ : *mechanics_;
    throw RunFailure(dead.describe() + " " + e.what() + where);
  } catch (const protocol::TimeoutError& e) {
    // The client names the channel, the silence and the step; we add the pid.
    std::string cause = e.what();
    const std::string prefix = link.name() + " service ";
    if (cause.rfind(prefix, 0) == 0) cause = cause.substr(prefix.size());
    // A CURVE server drops a client it refuses without a word: say so where it is likely.
    if (link.curve() && !link.client().ever_answered())
      cause += " (the link uses CurveZMQ and the service never answered: check launch.curve."
               "server_public_key, and that the service lists this client's key in its "
               "--curve-authorized-keys)";
    throw RunFailure(link.describe() + " " + cause);
  } catch (const protocol::RemoteError& e) {
    std::string reason = link.describe() + " reported an error" + where + ": " + e.what();
    if (e.error().has_report() && !e.error().report().message().empty())
      reason += " (" + e.error().report().message() + ")";
    throw RunFailure(reason);
  } catch (const std::exception& e) {
    if (interrupt_requested()) throw Interrupted("interrupted");
    throw RunFailure(link.describe() + " failed" + where + ": " + e.what());
  }
}

v1::GrowthReply Session::grow(std::uint32_t step, double begin, double end, bool output) {
  v1::Envelope request;
  v1::GrowthStep* g = request.mutable_growth_step();
  g->set_time_begin(begin);
  g->set_time_end(end);
  if (have_kinematics_) *g->mutable_kinematics() = kinematics_;
  g->set_include_network(output);
  g->set_include_fields(output);
  v1::Envelope reply = call(*growth_, std::move(request), step, 0, growth_totals_);
  if (reply.growth_reply().phi_size() != static_cast<int>(mesh_.element_count()))
    throw RunFailure(growth_->describe() + " sent " +
                     std::to_string(reply.growth_reply().phi_size()) + " φ values for " +
                     std::to_string(mesh_.element_count()) + " elements at step " +
                     std::to_string(step));
  last_growth_stats_ = reply.growth_reply().statistics();
  return std::move(*reply.mutable_growth_reply());
}

v1::MechanicsReply Session::solve(std::uint32_t step, double time, const v1::GrowthReply& growth,
                                  bool with_sprouts, StepStats& stats) {
  v1::MechanicsReply last;
  v1::Kinematics combined;
  const std::uint32_t solves = std::max<std::uint32_t>(1, config_.mechanics.solves_per_step());
  for (std::uint32_t i = 0; i < solves; ++i) {
    v1::Envelope request;
    v1::MechanicsSolve* m = request.mutable_mechanics_solve();
    m->set_time(time);
    if (with_sprouts) *m->mutable_sprouts() = growth.sprouts();
    *m->mutable_phi() = growth.phi();
    *m->mutable_density() = growth.density();
    v1::Envelope reply = call(*mechanics_, std::move(request), step, i, mechanics_totals_);
    last = std::move(*reply.mutable_mechanics_reply());
    const auto& r = last.report();
    if (!r.converged())
      throw RunFailure(mechanics_->describe() + " returned an unconverged solve at step " +
                       std::to_string(step) + ": " + r.message());
    stats.newton_iterations += r.newton_iterations();
    // Growth convects by the increment since the kinematics it last saw: the sum over the solves.
    if (i == 0) {
      combined = last.kinematics();
    } else {
      auto* inc = combined.mutable_displacement_increment();
      const auto& add = last.kinematics().displacement_increment();
      if (inc->size() == add.size())
        for (int k = 0; k < add.size(); ++k) inc->Set(k, inc->Get(k) + add.Get(k));
      *combined.mutable_displacement() = last.kinematics().displacement();
      *combined.mutable_deformation_gradient() = last.kinematics().deformation_gradient();
      *combined.mutable_jacobian() = last.kinematics().jacobian();
    }
  }
  const std::size_t n3 = 3 * mesh_.node_count();
  if (static_cast<std::size_t>(combined.displacement_size()) != n3 ||
      static_cast<std::size_t>(combined.displacement_increment_size()) != n3)
    throw RunFailure(mechanics_->describe() + " sent kinematics of the wrong size at step " +
                     std::to_string(step));
  kinematics_ = std::move(combined);
  have_kinematics_ = true;
  last_contraction_ = last.contraction();
  newton_total_ += stats.newton_iterations;
  return last;
}

void Session::checkpoint(std::uint32_t step) {
  char name[32];
  std::snprintf(name, sizeof name, "step_%04u", step);
  const fs::path dir = fs::path(run_dir_.path()) / "checkpoints" / name;
  fs::create_directories(dir);
  for (auto* pair : {&growth_, &mechanics_}) {
    ServiceLink& link = **pair;
    ServiceTotals& totals = &link == growth_.get() ? growth_totals_ : mechanics_totals_;
    v1::Envelope request;
    request.mutable_checkpoint();
    v1::Envelope reply = call(link, std::move(request), step, 0, totals);
    std::ofstream out(dir / (link.name() + ".state"), std::ios::binary);
    out << reply.checkpoint_reply().state();
    std::ofstream(dir / (link.name() + ".format")) << reply.checkpoint_reply().format() << "\n";
  }
}

void Session::record_step(StepStats& s, const v1::GrowthReply& g, const v1::MechanicsReply& m,
                          SteadyClock::time_point started) {
  const auto& st = g.statistics();
  s.tips = st.active_tips();
  s.stress_sprouts = st.stress_sprouts();
  s.segments = st.segments();
  s.length = st.total_length();
  s.branch_points = st.branch_points();
  s.anastomoses = st.anastomoses();
  s.phi = st.mean_phi();
  s.exx = m.contraction().exx();
  s.eyy = m.contraction().eyy();
  s.ezz = m.contraction().ezz();
  s.wall = since(started);
  stats_->add(s);
  const std::uint32_t n = static_cast<std::uint32_t>(times_.size());
  if (s.step > 0) step_wall_sum_ += s.wall;
  const double eta = s.step > 0 ? step_wall_sum_ / s.step * (n - s.step) : -1;
  progress_.step(s, n, eta);
}

nlohmann::json Session::summary() const {
  const auto& st = last_growth_stats_;
  const double total = since(started_);
  const double waits = growth_totals_.wait + mechanics_totals_.wait;
  const double computes = growth_totals_.compute + mechanics_totals_.compute;
  return {
      {"run_id", run_id_},
      {"seed", config_.run.seed},
      {"steps", times_.size()},
      {"end_time", times_.empty() ? 0.0 : times_.back()},
      {"last_step", current_step_},
      {"last_request", current_kind_},
      {"time", st.time()},
      {"contraction",
       {{"exx", last_contraction_.exx()},
        {"eyy", last_contraction_.eyy()},
        {"ezz", last_contraction_.ezz()}}},
      {"alignment_histogram",
       {{"bin_width_deg", st.alignment_bin_width_deg()},
        {"fractions", std::vector<double>(st.alignment_histogram().begin(),
                                          st.alignment_histogram().end())}}},
      {"counts",
       {{"active_tips", st.active_tips()},
        {"stress_sprouts", st.stress_sprouts()},
        {"segments", st.segments()},
        {"total_length_um", st.total_length()},
        {"branch_points", st.branch_points()},
        {"anastomoses", st.anastomoses()},
        {"free_ends", st.free_ends()},
        {"fragments", st.fragments()}}},
      {"mean_phi", st.mean_phi()},
      {"newton_iterations", newton_total_},
      {"wall_time_s",
       {{"total", total},
        {"growth_compute", growth_totals_.compute},
        {"mechanics_compute", mechanics_totals_.compute},
        {"growth_wait", growth_totals_.wait},
        {"mechanics_wait", mechanics_totals_.wait},
        {"transport", std::max(0.0, waits - computes)},
        {"orchestrator", std::max(0.0, total - waits)}}},
      {"frames", frames_ ? frames_->frames() : 0},
      {"services", service_info_},
  };
}

void Session::stop_services(const std::string& reason, const ServiceLink* failed) {
  for (ServiceLink* link : {growth_.get(), mechanics_.get()}) {
    if (link) link->stop(reason, link != failed);
  }
}

int Session::run() {
  run_dir_.write_text("config.yaml", resolved_yaml(config_));
  v1::TraceHeader header;
  header.set_protocol_version(protocol::kProtocolVersion);
  header.set_config_yaml(resolved_yaml(config_));
  header.set_build_id(protocol::build_id());
  header.set_seed(config_.run.seed);
  header.set_run_id(run_id_);
  header.set_created_unix(protocol::unix_now());
  trace_ = std::make_unique<protocol::TraceWriter>(run_dir_.file("trace.pb"), header);
  stats_ = std::make_unique<StatsTable>(run_dir_.file("stats.csv"));
  frames_ = std::make_unique<FrameWriter>(run_dir_.path(), mesh_);
  const std::uint32_t n_steps = static_cast<std::uint32_t>(times_.size());
  char intro[512];
  std::snprintf(intro, sizeof intro, "run %s: %zu elements, %u steps to day %g, writing %s",
                run_id_.c_str(), mesh_.element_count(), n_steps, times_.back(),
                run_dir_.path().c_str());
  progress_.note(intro);

  std::string status = "completed", reason;
  int code = kExitCompleted;
  const ServiceLink* failed = nullptr;
  try {
    start_services();
    for (ServiceLink* link : {growth_.get(), mechanics_.get()}) {
      v1::Envelope init = link == growth_.get() ? growth_init(config_, mesh_)
                                                : mechanics_init(config_, mesh_);
      ServiceTotals& totals = link == growth_.get() ? growth_totals_ : mechanics_totals_;
      v1::Envelope reply = call(*link, std::move(init), 0, 0, totals);
      try {
        check_init_reply(reply.init_reply(), mesh_);
      } catch (const std::exception& e) {
        failed = link;
        throw RunFailure(link->describe() + ": " + e.what());
      }
      const auto& r = reply.init_reply();
      service_info_[link->name()] = {{"name", r.service_name()},
                                     {"version", r.service_version()},
                                     {"backend", r.backend()},
                                     {"endpoint", link->endpoint()}};
    }

    // Step 0: the seeded state, the initial no-load solve, frame 0.
    auto t0 = SteadyClock::now();
    StepStats s0;
    const ServiceTotals g_before0 = growth_totals_, m_before0 = mechanics_totals_;
    v1::GrowthReply g = grow(0, 0.0, 0.0, true);
    v1::MechanicsReply m = solve(0, 0.0, g, false, s0);
    split_times(s0, g_before0, m_before0);
    frames_->write(0.0, g, m);
    record_step(s0, g, m, t0);

    double t_prev = 0;
    for (std::uint32_t n = 1; n <= n_steps; ++n) {
      const auto t_start = SteadyClock::now();
      const bool output = n < n_steps && n % config_.run.output_interval == 0;
      StepStats s;
      s.step = n;
      s.time = times_[n - 1];
      const ServiceTotals g_before = growth_totals_, m_before = mechanics_totals_;
      g = grow(n, t_prev, s.time, output);
      m = solve(n, s.time, g, true, s);
      split_times(s, g_before, m_before);
      if (output) frames_->write(s.time, g, m);
      if (config_.run.checkpoint_interval > 0 && n % config_.run.checkpoint_interval == 0)
        checkpoint(n);
      record_step(s, g, m, t_start);
      t_prev = s.time;
    }
    // Apply the last solve to the network, so the final frame is consistent.
    g = grow(n_steps + 1, t_prev, t_prev, true);
    frames_->write(t_prev, g, m);
  } catch (const Interrupted& e) {
    status = "interrupted";
    reason = std::string("stopped by signal ") + std::to_string(interrupt_signal()) +
             " during step " + std::to_string(current_step_) + " (" + current_kind_ + ")";
    code = kExitInterrupted;
  } catch (const ServiceFailure& e) {
    // Only start-up reaches here (calls turn it into RunFailure): spawn or endpoint wait.
    status = "failed";
    code = kExitFailed;
    ServiceLink* link = growth_ && e.service() == growth_->name() ? growth_.get() : mechanics_.get();
    reason = (link ? link->describe() : e.service() + " service") + " failed while starting: " +
             e.what();
    failed = link;
  } catch (const RunFailure& e) {
    status = "failed";
    reason = e.what();
    code = kExitFailed;
    // The service named first in the message is the one that failed: do not wait on it.
    if (growth_ && reason.rfind(growth_->describe(), 0) == 0) failed = growth_.get();
    else if (mechanics_ && reason.rfind(mechanics_->describe(), 0) == 0) failed = mechanics_.get();
  } catch (const std::exception& e) {
    status = "failed";
    reason = std::string("during step ") + std::to_string(current_step_) + ": " + e.what();
    code = kExitFailed;
    failed = nullptr;
  }
  if (code != kExitCompleted) {
    // The failed service may be wedged: do not wait on it; stop it and the other one.
    if (failed == nullptr && code == kExitFailed) {
      if (growth_) growth_->stop(reason, false);
      if (mechanics_) mechanics_->stop(reason, false);
    }
  }
  stop_services(status == "completed" ? "run completed" : reason, failed);
  if (trace_) trace_->flush();
  run_dir_.finish(status, reason, summary());
  nlohmann::json done{{"event", "finished"}, {"status", status}, {"reason", reason},
                      {"run_dir", run_dir_.final_path()}};
  progress_.event(done);
  if (code == kExitCompleted) {
    progress_.note("done in " + Progress::duration(since(started_)) + ": " +
                   run_dir_.final_path());
  } else {
    std::fprintf(stderr, "angio-run: %s\nangio-run: run directory %s marked %s\n",
                 reason.c_str(), run_dir_.final_path().c_str(), status.c_str());
  }
  return code;
}

}  // namespace

int run_session(const RunConfig& config, const SessionOptions& options) {
  Session session(config, options);
  return session.run();
}

}  // namespace angio::orchestrator
