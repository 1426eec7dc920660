#include "protocol/service_host.hpp"

#include <atomic>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <set>
#include <optional>

#include <CLI/CLI.hpp>

#include "protocol/curve_authenticator.hpp"
#include "protocol/version.hpp"
#include <zmq_addon.hpp>

namespace angio::protocol {
namespace {

// The session state the host itself checks; physics state is the handler's. A session belongs to
// the connection whose Init opened it (`peer`, the ROUTER's routing id of that connection): any
// other connection's request is refused, so a second client on the same port cannot steer a run.
struct Session {
  bool initialised = false;
  std::string peer;
  std::string run_id;
  std::uint32_t last_step = 0;
  std::uint32_t last_iteration = 0;
  bool any_work = false;
};

class Host {
 public:
  Host(const ServiceOptions& o, const RequestHandler& h) : options_(o), handler_(h), socket_(context_, zmq::socket_type::router) {}

  int run() {
    bind();
    log("listening on " + socket_.get(zmq::sockopt::last_endpoint) + " (" + version_line(options_.program) +
        (options_.curve.server_secret.empty() ? ", plain" : ", CURVE") + ")");
    for (;;) {
      std::vector<zmq::message_t> frames;
      if (!zmq::recv_multipart(socket_, std::back_inserter(frames))) continue;
      if (frames.size() < 2) continue;  // not from a DEALER/REQ peer: nothing to answer to
      const bool delimited = frames.size() >= 3 && frames[1].size() == 0;
      route_ = {frames[0].to_string(), delimited};
      const auto& payload = frames.back();
      if (handle(std::string_view(static_cast<const char*>(payload.data()), payload.size()))) return 0;
    }
  }

 private:
  struct Route {
    std::string identity;
    bool delimited = false;
  };

  void bind() {
    check_endpoint(options_.endpoint);
    if (!options_.allow_non_loopback && !is_loopback(options_.endpoint))
      throw std::runtime_error("refusing to bind " + options_.endpoint +
                               ": not a loopback address (pass --allow-remote to serve other hosts)");
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(options_.max_message_bytes));
    if (!options_.curve.server_secret.empty()) {
      if (!options_.authorized_clients.empty())
        authenticator_ = std::make_unique<CurveAuthenticator>(
            context_, std::set<std::string>(options_.authorized_clients.begin(), options_.authorized_clients.end()));
      socket_.set(zmq::sockopt::curve_server, 1);
      socket_.set(zmq::sockopt::curve_secretkey, options_.curve.server_secret);
    }
    try {
      socket_.bind(options_.endpoint);
    } catch (const zmq::error_t& e) {
      throw std::runtime_error("cannot bind " + options_.endpoint + ": " + e.what());
    }
    check_bound_address();
    if (!options_.endpoint_file.empty()) {
      // Written whole and renamed, so a reader never sees half an address.
      const std::string tmp = options_.endpoint_file + ".tmp";
      std::ofstream(tmp) << socket_.get(zmq::sockopt::last_endpoint) << "\n";
      std::filesystem::rename(tmp, options_.endpoint_file);
    }
  }

  // ZeroMQ resolves a bind host as an interface name before anything else, so "localhost" may not
  // be where it ends up: the address actually bound is what must be loopback.
  void check_bound_address() {
    const std::string bound = socket_.get(zmq::sockopt::last_endpoint);
    if (options_.allow_non_loopback || bound.rfind("tcp://", 0) != 0) return;
    if (!is_loopback_address(tcp_host(bound))) {
      socket_.close();
      throw std::runtime_error("refusing " + options_.endpoint + ": it bound " + bound +
                               ", not a loopback address (pass --allow-remote to serve other hosts)");
    }
  }

  // Returns true when the service should stop (after Shutdown).
  bool handle(std::string_view bytes) {
    v1::Envelope request;
    try {
      request = parse_envelope(bytes);
      check_session(request);
    } catch (const ProtocolError& e) {
      log_refusal(request, make_error(e.code(), e.what()));
      send_error(request, e.code(), e.what());
      return false;
    }
    const bool shutdown = request.has_shutdown();
    const auto started = Clock::now();
    v1::Envelope reply;
    try {
      reply = run_handler(request);
    } catch (const ProtocolError& e) {
      reply = make_error(e.code(), e.what());
    } catch (const std::exception& e) {
      reply = make_error(v1::INTERNAL, std::string("internal error: ") + e.what());
    }
    if (shutdown && !reply.has_error()) reply.mutable_shutdown_reply();
    if (shutdown && reply.has_error()) {
      reply.Clear();  // shutting down anyway: the handler's complaint goes to stderr only
      reply.mutable_shutdown_reply();
    }
    if (!reply.has_error() && reply.body_case() != expected_reply(request.body_case()))
      reply = make_error(v1::INTERNAL, "service produced " + body_kind(reply) + " for " + body_kind(request));
    if (!reply.has_error()) advance_session(request, reply);
    last_reply_was_error_ = reply.has_error();
    if (reply.has_error()) log_refusal(request, reply);
    const double compute = std::chrono::duration<double>(Clock::now() - started).count();
    send(request, std::move(reply), compute);
    // A resumed run continues the numbering of the run it resumes (Restore.last_sequence).
    if (request.has_restore() && request.restore().last_sequence() > 0 && !last_reply_was_error_)
      sequence_ = request.restore().last_sequence();
    if (shutdown) log("shut down (" + request.shutdown().reason() + ") after " + std::to_string(requests_) + " requests");
    return shutdown;
  }

  // Init always opens a new session, replacing the last: an orchestrator that was killed leaves
  // its session behind, and the next run must be able to start (who may connect at all is the
  // transport's business: the private ipc folder or CURVE, docs/protocol.md#security). Every
  // other request, Shutdown included, must come from the session's connection with its run id.
  // Shutdown before any Init stops an idle service that holds no run.
  void check_session(const v1::Envelope& r) {
    if (!is_request(r))
      throw ProtocolError(v1::UNEXPECTED_MESSAGE, "a service does not take " + body_kind(r) + " messages");
    if (r.has_init()) return;
    if (!session_.initialised) {
      if (r.has_shutdown()) return;
      throw ProtocolError(v1::NOT_INITIALISED, body_kind(r) + " before init");
    }
    if (route_.identity != session_.peer)
      throw ProtocolError(v1::NOT_THIS_SESSION, body_kind(r) + " from a connection that did not open this session "
                                                    "(only the client that sent Init may drive the run)");
    if (r.run_id() != session_.run_id)
      throw ProtocolError(v1::WRONG_STEP, "run id '" + r.run_id() + "' is not this session's '" + session_.run_id + "'");
    if (r.step() < session_.last_step)
      throw ProtocolError(v1::WRONG_STEP, body_kind(r) + " for step " + std::to_string(r.step()) +
                                              " after step " + std::to_string(session_.last_step));
    const bool work = r.has_growth_step() || r.has_mechanics_solve();
    if (work && session_.any_work && r.step() == session_.last_step && r.iteration() <= session_.last_iteration)
      throw ProtocolError(v1::WRONG_STEP, body_kind(r) + " for step " + std::to_string(r.step()) + " iteration " +
                                              std::to_string(r.iteration()) + " repeats or precedes iteration " +
                                              std::to_string(session_.last_iteration));
  }

  void advance_session(const v1::Envelope& r, const v1::Envelope& reply) {
    ++requests_;
    if (r.has_init()) {
      log(session_.initialised ? "session " + r.run_id() + " opened, replacing " + session_.run_id
                               : "session " + r.run_id() + " opened");
      session_ = Session{};  // Init starts a new run (a long-lived remote service serves many)
      session_.initialised = true;
      session_.peer = route_.identity;
      session_.run_id = r.run_id();
      sequence_ = 0;  // numbering is per session, so a long-lived service gives reproducible traces
    } else if (r.has_growth_step() || r.has_mechanics_solve()) {
      session_.last_step = r.step();
      session_.last_iteration = r.iteration();
      session_.any_work = true;
    } else if (r.has_restore()) {
      session_.last_step = reply.restore_reply().step();
      session_.last_iteration = 0;
      session_.any_work = false;
    }
  }

  // The handler runs on a worker thread; this thread keeps the peer informed with heartbeats.
  v1::Envelope run_handler(const v1::Envelope& request) {
    std::mutex m;
    std::string activity = body_kind(request);
    auto set_activity = [&](std::string a) { std::lock_guard<std::mutex> lock(m); activity = std::move(a); };
    auto future = std::async(std::launch::async, [&] { return handler_(request, set_activity); });
    const auto started = Clock::now();
    const auto interval = std::chrono::duration<double>(options_.heartbeat_interval_seconds);
    while (future.wait_for(interval) != std::future_status::ready) {
      v1::Envelope hb;
      hb.mutable_heartbeat()->set_elapsed_seconds(std::chrono::duration<double>(Clock::now() - started).count());
      {
        std::lock_guard<std::mutex> lock(m);
        hb.mutable_heartbeat()->set_activity(activity);
      }
      send(request, std::move(hb), 0);
    }
    return future.get();
  }

  void send_error(const v1::Envelope& request, v1::ErrorCode code, const std::string& reason) {
    send(request, make_error(code, reason), 0);
  }

  // One line per event on stderr (the run directory's growth.log / mechanics.log): UTC time,
  // program, what happened. Refusals are counted, and logged up to a bound, so a flood of bad
  // messages cannot fill the disk.
  void log(const std::string& what) const {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
    std::fprintf(stderr, "%s %s: %s\n", when, options_.program.c_str(), what.c_str());
    std::fflush(stderr);
  }
  void log_refusal(const v1::Envelope& request, const v1::Envelope& reply) {
    constexpr std::uint64_t kLoggedRefusals = 100;
    if (++refusals_ > kLoggedRefusals) return;
    log("refused " + body_kind(request) + " (step " + std::to_string(request.step()) + "): " +
        v1::ErrorCode_Name(reply.error().code()) + ": " + reply.error().reason().substr(0, 300) +
        (refusals_ == kLoggedRefusals ? " (further refusals are not logged)" : ""));
  }

  void send(const v1::Envelope& request, v1::Envelope reply, double compute_seconds) {
    reply.set_protocol_version(kProtocolVersion);
    reply.set_run_id(request.run_id());
    reply.set_step(request.step());
    reply.set_iteration(request.iteration());
    reply.set_sender(options_.sender);
    reply.set_sequence(sequence_for(request, reply));
    reply.mutable_timing()->set_compute_seconds(compute_seconds);
    reply.mutable_timing()->set_wall_clock_unix(unix_now());
    std::string bytes = reply.SerializeAsString();
    if (bytes.size() > options_.max_message_bytes) bytes = oversized(request, reply, bytes.size());
    socket_.send(zmq::buffer(route_.identity), zmq::send_flags::sndmore);
    if (route_.delimited) socket_.send(zmq::message_t(), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(bytes), zmq::send_flags::none);
  }

  // The peer would drop a reply over the cap unread and wait in vain: tell it why instead.
  std::string oversized(const v1::Envelope& request, const v1::Envelope& reply, std::size_t size) const {
    v1::Envelope error = make_error(v1::INVALID_ARGUMENT,
                                    body_kind(reply) + " of " + std::to_string(size) + " bytes exceeds the message cap of " +
                                        std::to_string(options_.max_message_bytes) + " bytes (--max-message-bytes)");
    error.set_protocol_version(kProtocolVersion);
    error.set_run_id(request.run_id());
    error.set_step(request.step());
    error.set_iteration(request.iteration());
    error.set_sender(options_.sender);
    error.set_sequence(reply.sequence());
    return error.SerializeAsString();
  }

  // Replies are numbered per session, so that a trace is the same whoever else knocked.
  // Heartbeats are liveness only: numbering them would make reply payloads depend on timing.
  std::uint64_t sequence_for(const v1::Envelope& request, const v1::Envelope& reply) {
    if (reply.has_heartbeat()) return 0;
    if (request.has_init() && reply.has_error()) return 1;  // no session opened, none disturbed
    if (session_.initialised && route_.identity != session_.peer) return 0;  // a stranger's refusal
    return ++sequence_;
  }

  const ServiceOptions& options_;
  const RequestHandler& handler_;
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::unique_ptr<CurveAuthenticator> authenticator_;  // after the socket: it outlives the socket's sessions
  Session session_;
  Route route_;
  std::uint64_t sequence_ = 0;
  bool last_reply_was_error_ = false;
  std::uint64_t requests_ = 0, refusals_ = 0;
};

}  // namespace

int run_service(const ServiceOptions& options, const RequestHandler& handler) {
  Host host(options, handler);
  return host.run();
}

ServiceOptions parse_service_command_line(int argc, char** argv, v1::Sender sender, const std::string& program) {
  ServiceOptions o;
  o.sender = sender;
  o.program = program;
  CLI::App app{program + ": an angiocosim service speaking protocol v" + std::to_string(kProtocolVersion)};
  app.add_option("--bind", o.endpoint, "endpoint to bind: ipc://PATH or tcp://HOST:PORT (PORT may be *)")
      ->required();
  app.add_option("--endpoint-file", o.endpoint_file, "write the bound endpoint to this file");
  app.add_option("--heartbeat", o.heartbeat_interval_seconds, "seconds between heartbeats during a request")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-message-bytes", o.max_message_bytes,
                 "largest message taken or sent (default " + std::to_string(kDefaultMessageCapBytes) + ")")
      ->check(CLI::PositiveNumber);
  app.add_flag("--allow-remote", o.allow_non_loopback, "allow binding a non-loopback address");
  std::string secret_file, authorized_file;
  auto* secret = app.add_option("--curve-secret-file", secret_file,
                                "file holding this server's CURVE secret key (Z85): encrypt the link and "
                                "prove the server's identity")
                     ->check(CLI::ExistingFile);
  app.add_option("--curve-authorized-keys", authorized_file,
                 "file listing the client public keys (Z85, one per line) to admit; others are refused")
      ->check(CLI::ExistingFile)
      ->needs(secret);
  app.set_version_flag("--version", [program] { return version_line(program); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes (105, 106, ...) are not ours: --help and --version are 0, the rest usage (2).
    std::exit(app.exit(e) == 0 ? 0 : 2);
  }
  try {
    if (!secret_file.empty()) o.curve.server_secret = read_curve_key_file(secret_file);
    if (!authorized_file.empty()) o.authorized_clients = read_curve_key_list(authorized_file);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    std::exit(2);
  }
  return o;
}

}  // namespace angio::protocol
