#include "orchestrator/session/services.hpp"

#include "protocol/kinematics_reference.hpp"
#include "protocol/network_reference.hpp"
#include "protocol/reply_checks.hpp"
#include "protocol/resource_limits.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <filesystem>

#include "orchestrator/session/init_messages.hpp"
#include "orchestrator/supervision/interrupt.hpp"

namespace angio::orchestrator {

namespace fs = std::filesystem;

// A failure here ($TMPDIR missing or not writable) is kept for start(): the run directory exists
// by now, so it must end as a failed run with this reason, not as an exception from the setup.
// An ipc socket path holds at most 107 bytes (sun_path): a $TMPDIR too long for
// "angio-run-XXXXXX/mechanics.sock" (common on clusters) falls back to /tmp, and says so.
SocketDir::SocketDir() {
  std::error_code ec;
  fs::path tmp = fs::temp_directory_path(ec);
  if (ec) {
    problem_ = "no folder for the service sockets: $TMPDIR: " + ec.message();
    return;
  }
  constexpr std::size_t kMaxSocketPath = 107, kSuffix = sizeof("/angio-run-XXXXXX/mechanics.sock") - 1;
  if (tmp.string().size() + kSuffix > kMaxSocketPath) {
    note_ = "$TMPDIR (" + tmp.string() + ", " + std::to_string(tmp.string().size()) +
            " characters) is too long for an ipc socket path (at most " + std::to_string(kMaxSocketPath) +
            " bytes): the service sockets go to /tmp instead (set TMPDIR to a short folder to choose)";
    tmp = "/tmp";
  }
  std::string tmpl = (tmp / "angio-run-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    problem_ = "no folder for the service sockets: cannot create " + tmpl + ": " + std::strerror(errno);
  else
    path_ = tmpl;
}

SocketDir::~SocketDir() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

void SocketDir::require() const {
  if (!problem_.empty()) throw std::runtime_error(problem_);
}

namespace {

// The client names the channel, the silence and the step; the link's description adds the pid.
std::string timeout_cause(ServiceLink& link, const protocol::TimeoutError& e) {
  std::string cause = e.what();
  const std::string prefix = link.name() + " service ";
  if (cause.rfind(prefix, 0) == 0) cause = cause.substr(prefix.size());
  // A CURVE server drops a client it refuses without a word: say so where it is likely.
  if (link.configured_curve() && !link.client().ever_answered())
    cause += " (the link uses CurveZMQ and the service never answered: check launch.curve."
             "server_public_key, and that the service lists this client's key in its "
             "--curve-authorized-keys)";
  return cause;
}

// A linearised (small-strain) step iterates nothing: its residual has no tolerance to meet.
double residual_tolerance_to_meet(const v1::MechanicsConfig& mechanics) {
  return mechanics.backend() == "small_strain" ? 0.0 : mechanics.solver().residual_tolerance();
}

std::string error_reply_text(const ServiceLink& link, const protocol::RemoteError& e,
                             const std::string& where) {
  std::string text = link.describe() + " reported an error" + where + ": " + e.what();
  if (e.error().has_report() && !e.error().report().message().empty())
    text += " (" + e.error().report().message() + ")";
  return text;
}

std::uint64_t message_cap(const geometry::HexMesh& mesh) {
  return protocol::message_size_cap(mesh.node_count(), mesh.element_count());
}

}  // namespace

Services::Services(const RunConfig& config, const geometry::HexMesh& mesh,
                   const std::string& log_dir)
    : config_(config),
      mesh_(mesh),
      growth_{Origin::kGrowth,
              std::make_unique<ServiceLink>("growth", config.growth_launch, log_dir,
                                            sockets_.path(), message_cap(mesh)),
              {}},
      mechanics_{Origin::kMechanics,
                 std::make_unique<ServiceLink>("mechanics", config.mechanics_launch, log_dir,
                                               sockets_.path(), message_cap(mesh)),
                 {}} {}

const Services::Member& Services::member_named(const std::string& name) const {
  return name == growth_.link->name() ? growth_ : mechanics_;
}

namespace {

v1::TraceHeader trace_header(const RunConfig& config, const std::string& run_id) {
  v1::TraceHeader header;
  header.set_protocol_version(protocol::kProtocolVersion);
  header.set_config_yaml(resolved_yaml(config));
  header.set_build_id(protocol::build_id());
  header.set_seed(config.run.seed);
  header.set_run_id(run_id);
  header.set_created_unix(protocol::unix_now());
  return header;
}

}  // namespace

void Services::open_trace(const std::string& path, const std::string& run_id) {
  trace_ = std::make_unique<protocol::TraceWriter>(path, trace_header(config_, run_id));
  recording_ = trace_.get();
}

void Services::continue_trace(const std::string& path, std::uint64_t keep_bytes,
                              const std::string& handshake_path, const std::string& run_id) {
  trace_ = protocol::TraceWriter::continue_at(path, keep_bytes);
  handshake_trace_ =
      std::make_unique<protocol::TraceWriter>(handshake_path, trace_header(config_, run_id));
  recording_ = handshake_trace_.get();
}

void Services::end_handshake() {
  if (handshake_trace_) handshake_trace_->finish("handshake done; the run goes on in trace.pb");
  recording_ = trace_.get();
}

void Services::start(const std::string& run_id,
                     const std::function<void(const ServiceStart&)>& started) {
  sockets_.require();
  if (!sockets_.note().empty()) std::fprintf(stderr, "angio-run: warning: %s\n", sockets_.note().c_str());
  try {
    for (Member* m : {&growth_, &mechanics_}) {
      m->link->spawn();
      ServiceStart info{m->link->name(), std::nullopt, {}};
      if (m->link->child()) info.pid = m->link->child()->pid();
      else info.endpoint = m->link->endpoint();
      started(info);
    }
    for (Member* m : {&growth_, &mechanics_}) {
      m->link->connect(context_, run_id);
      m->link->client().set_observer([this](const protocol::WireEvent& e) { record(e); });
      // Either service dying ends the run, whichever one we are waiting for.
      m->link->client().set_wait_hook([this] {
        growth_.link->check_alive();
        mechanics_.link->check_alive();
      });
    }
  } catch (const ServiceFailure& e) {
    start_failed(e);
  }
}

void Services::record(const protocol::WireEvent& e) {
  if (!recording_) return;  // run.trace: off
  if (config_.run.trace != "slim") {
    recording_->write(e.channel, e.direction, *e.envelope, e.wire_bytes, e.sent_unix, e.received_unix);
    return;
  }
  recording_->write(e.channel, e.direction, slimmed(e), e.wire_bytes, e.sent_unix, e.received_unix);
}

void Services::replayed_solves(std::uint32_t step, const std::vector<v1::MechanicsReply>& solves) {
  if (solves.empty()) return;
  solves_step_ = step;
  solves_.clear();
  for (const auto& s : solves) solves_.push_back(s.kinematics());
}

// A slim trace keeps by reference what it holds elsewhere: a frame reply's network (the .vtp
// frame has it) and a GrowthStep's kinematics (the previous step's mechanics replies fold to them).
v1::Envelope Services::slimmed(const protocol::WireEvent& e) {
  v1::Envelope out = *e.envelope;
  if (e.direction == v1::REPLY && out.has_mechanics_reply()) {
    if (out.step() != solves_step_) solves_.clear(), solves_step_ = out.step();
    solves_.push_back(out.mechanics_reply().kinematics());
  }
  if (e.direction == v1::REQUEST && out.has_growth_step() && !solves_.empty()) {
    std::vector<const v1::Kinematics*> solves;
    for (const auto& k : solves_) solves.push_back(&k);
    protocol::slim_kinematics(*out.mutable_growth_step(), solves_step_, solves);
  }
  if (e.direction == v1::REPLY && out.has_growth_reply() && out.growth_reply().has_network() &&
      !network_frame_file_.empty()) {
    protocol::slim_network(*out.mutable_growth_reply(), network_frame_file_);
    network_frame_file_.clear();
  }
  return out;
}

void Services::start_failed(const ServiceFailure& e) const {
  const Member& m = member_named(e.service());
  throw RunFailure({m.origin, e.kind()},
                   m.link->describe() + " failed while starting: " + e.what());
}

v1::InitReply Services::init(Origin service, v1::Envelope init) {
  Member& m = member(service);
  v1::Envelope reply = call(m, std::move(init), 0, 0);
  try {
    check_init_reply(reply.init_reply(), mesh_);
  } catch (const std::exception& e) {
    throw RunFailure({m.origin, FailureKind::kInvalidReply}, m.link->describe() + ": " + e.what());
  }
  return std::move(*reply.mutable_init_reply());
}

v1::GrowthReply Services::grow(std::uint32_t step, v1::GrowthStep request) {
  v1::Envelope envelope;
  *envelope.mutable_growth_step() = std::move(request);
  v1::Envelope reply = call(growth_, std::move(envelope), step, 0);
  const std::string problem = protocol::growth_reply_problem(reply.growth_reply(), mesh_.node_count(), mesh_.element_count());
  if (!problem.empty())
    fail(growth_, FailureKind::kInvalidReply,
         " sent an invalid reply at step " + std::to_string(step) + ": " + problem);
  last_growth_ = reply.growth_reply().statistics();  // only values that passed the checks
  return std::move(*reply.mutable_growth_reply());
}

v1::MechanicsReply Services::solve(std::uint32_t step, std::uint32_t iteration,
                                   v1::MechanicsSolve request) {
  v1::Envelope envelope;
  *envelope.mutable_mechanics_solve() = std::move(request);
  v1::Envelope reply = call(mechanics_, std::move(envelope), step, iteration);
  v1::MechanicsReply solved = std::move(*reply.mutable_mechanics_reply());
  const auto& report = solved.report();
  if (!report.converged())
    fail(mechanics_, FailureKind::kSolveFailed,
         " returned an unconverged solve at step " + std::to_string(step) + ": " +
             report.message());
  const std::string problem =
      protocol::mechanics_reply_problem(solved, mesh_.node_count(), mesh_.element_count(),
                                        residual_tolerance_to_meet(config_.mechanics));
  if (!problem.empty())
    fail(mechanics_, FailureKind::kInvalidReply,
         " sent an invalid reply at step " + std::to_string(step) + ": " + problem);
  return solved;
}

v1::CheckpointReply Services::checkpoint(Origin service, std::uint32_t step) {
  v1::Envelope request;
  request.mutable_checkpoint();
  v1::Envelope reply = call(member(service), std::move(request), step, 0);
  return std::move(*reply.mutable_checkpoint_reply());
}

void Services::restore(Origin service, const v1::CheckpointReply& saved, std::uint32_t step,
                       std::uint64_t last_request, std::uint64_t last_reply) {
  Member& m = member(service);
  v1::Envelope request;
  request.mutable_restore()->set_format(saved.format());
  request.mutable_restore()->set_state(saved.state());
  request.mutable_restore()->set_last_sequence(last_reply);
  const v1::Envelope reply = call(m, std::move(request), step, 0);
  if (reply.restore_reply().step() != step)
    fail(m, FailureKind::kInvalidReply,
         " restored a state of step " + std::to_string(reply.restore_reply().step()) +
             " from the checkpoint of step " + std::to_string(step));
  m.link->client().continue_numbering(last_request, last_reply);
}

v1::Envelope Services::call(Member& to, v1::Envelope request, std::uint32_t step,
                            std::uint32_t iteration) {
  last_step_ = step;
  last_request_ = protocol::body_kind(request);
  try {
    to.link->check_alive();
    v1::Envelope reply = to.link->client().call(std::move(request), step, iteration);
    to.time.wait += to.link->client().last_wait_seconds();
    to.time.compute += to.link->client().last_remote_compute_seconds();
    return reply;
  } catch (const Interrupted&) {
    throw;
  } catch (...) {
    rethrow_call_failure(to);
  }
}

// Called from call()'s handler: names the exception in flight by its origin and kind. A service
// that fails while a signal is pending most likely got the signal too: that is an interruption.
void Services::rethrow_call_failure(Member& to) const {
  ServiceLink& link = *to.link;
  const std::string where =
      " during step " + std::to_string(last_step_) + " (" + last_request_ + ")";
  try {
    throw;
  } catch (const protocol::TraceWriteError& e) {
    // The wire hook could not record a message: our failure, not the service's.
    throw RunFailure({Origin::kOrchestrator, FailureKind::kInternal},
                     std::string("cannot record the trace") + where + ": " + e.what());
  } catch (const ServiceFailure& e) {
    if (interrupt_requested()) throw Interrupted("interrupted");
    // The wait hook checks both services: the one that died may be the one we were not calling.
    const Member& dead = member_named(e.service());
    throw RunFailure({dead.origin, e.kind()}, dead.link->describe() + " " + e.what() + where);
  } catch (const protocol::TimeoutError& e) {
    throw RunFailure({to.origin, FailureKind::kTimeout, v1::TIMEOUT},
                     link.describe() + " " + timeout_cause(link, e));
  } catch (const protocol::RemoteError& e) {
    throw RunFailure({to.origin, FailureKind::kErrorReply, e.error().code()},
                     error_reply_text(link, e, where));
  } catch (const protocol::ProtocolError& e) {
    if (interrupt_requested()) throw Interrupted("interrupted");
    throw RunFailure({to.origin, FailureKind::kProtocolError, e.code()},
                     link.describe() + " failed" + where + ": " + e.what());
  } catch (const std::exception& e) {
    if (interrupt_requested()) throw Interrupted("interrupted");
    throw RunFailure({to.origin, FailureKind::kTransport},
                     link.describe() + " failed" + where + ": " + e.what());
  }
}

void Services::fail(const Member& from, FailureKind kind, const std::string& what) const {
  throw RunFailure({from.origin, kind}, from.link->describe() + what);
}

void Services::stop(const std::string& reason, std::optional<FailureCause> failed) {
  for (Member* m : {&growth_, &mechanics_}) {
    // A service that failed may be wedged: it gets no Shutdown, only signals. After our own
    // failure we trust neither to answer.
    const bool healthy = !failed || (failed->origin != Origin::kOrchestrator &&
                                     failed->origin != m->origin);
    m->link->stop(reason, healthy);
  }
  // The end records come after the Shutdown: a trace without one was cut off.
  if (handshake_trace_ && recording_ == handshake_trace_.get()) handshake_trace_->finish(reason);
  if (trace_) trace_->finish(reason);
}

}  // namespace angio::orchestrator
