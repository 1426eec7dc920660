#pragma once
// The two services of one run and the one path every request to them takes. Call order:
//   Services(...) -> open_trace() -> start() -> init(growth), init(mechanics)
//                 -> grow/solve/checkpoint* -> stop()
//
// Every request goes through call(), which keeps each service's compute and wait totals,
// remembers the step and body kind of the last request (for the failure record), and turns every
// way a call can fail into a RunFailure with its FailureCause: which service, what kind, and the
// protocol's ErrorCode when there is one. A signal becomes Interrupted.
//
// The trace (trace.pb) is written here too, from the client's wire hook: it records each message
// as it passes, the request a service died on and the Shutdown at the end included, which no
// step-level observer could see.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "geometry/hex_mesh.hpp"
#include "orchestrator/config/run_config.hpp"
#include "orchestrator/coupling/coupling_scheme.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/supervision/service_link.hpp"
#include "protocol/trace.hpp"

namespace angio::orchestrator {

// A private folder for ipc sockets and endpoint files, removed when the run ends. Making it
// cannot fail the constructor: require() reports the failure when the services start.
class SocketDir {
 public:
  SocketDir();
  ~SocketDir();
  SocketDir(const SocketDir&) = delete;
  SocketDir& operator=(const SocketDir&) = delete;
  const std::string& path() const { return path_; }
  // Why the folder is not under $TMPDIR (empty when it is): printed as a warning.
  const std::string& note() const { return note_; }
  // Throws std::runtime_error with the reason when the folder could not be made.
  void require() const;

 private:
  std::string path_;
  std::string problem_;
  std::string note_;
};

class Services final : public CoupledServices {
 public:
  // Logs go to log_dir/{growth,mechanics}.log.
  Services(const RunConfig& config, const geometry::HexMesh& mesh, const std::string& log_dir);

  // trace.pb at `path`, its header naming this run; before start(), so Init is recorded.
  void open_trace(const std::string& path, const std::string& run_id);
  // A resumed run: trace.pb cut to its first keep_bytes and continued; the handshake that puts the
  // services back (Init, Restore) is recorded in its own trace at handshake_path, with the same
  // kind of header, until restore() of both is done. Before start().
  void continue_trace(const std::string& path, std::uint64_t keep_bytes,
                      const std::string& handshake_path, const std::string& run_id);
  // Where the main trace has got to (bytes): what a checkpoint records to cut it at.
  std::uint64_t trace_bytes() const { return trace_ ? trace_->bytes() : 0; }
  // Spawns both (or takes their endpoints), then connects both; `started` hears of each spawn.
  // Throws std::runtime_error when there is no socket folder (SocketDir::require).
  void start(const std::string& run_id, const std::function<void(const ServiceStart&)>& started);
  // Sends the Init and checks the reply against the mesh.
  v1::InitReply init(Origin service, v1::Envelope init);
  v1::GrowthReply grow(std::uint32_t step, v1::GrowthStep request) override;
  v1::MechanicsReply solve(std::uint32_t step, std::uint32_t iteration,
                           v1::MechanicsSolve request) override;
  v1::CheckpointReply checkpoint(Origin service, std::uint32_t step);
  // Puts a service back to a checkpoint of `step` (after its Init) and continues the numbering
  // of the run being resumed: the sequences of the last request and reply its trace kept. The
  // service must answer that the state is of `step`.
  void restore(Origin service, const v1::CheckpointReply& saved, std::uint32_t step,
               std::uint64_t last_request, std::uint64_t last_reply);
  // After the last restore(): from here on every message goes to the main trace.
  void end_handshake();
  // Shutdown (when healthy) and termination of both, then the trace gets its end record with
  // `reason` (throws protocol::TraceWriteError when it cannot be written). `failed`: the
  // cause of the failure that ends the run, if any; that service is not waited on, and after
  // the orchestrator's own failure neither is.
  void stop(const std::string& reason, std::optional<FailureCause> failed);

  const std::string& endpoint(Origin service) const { return member(service).link->endpoint(); }
  ServiceTime time(Origin service) const { return member(service).time; }
  std::uint32_t last_step() const { return last_step_; }
  const std::string& last_request() const { return last_request_; }
  // The next GrowthReply's network goes to this frame file (relative to the run directory); a
  // slim trace (run.trace: slim) records the reference instead of the network.
  // Empty: the network is recorded in full. Holds for one reply.
  void expect_network_frame(std::string file) { network_frame_file_ = std::move(file); }
  // A resumed run: the recorded solves of a replayed step, which the next GrowthStep's
  // kinematics reference in a slim trace, as in the run that recorded them.
  void replayed_solves(std::uint32_t step, const std::vector<v1::MechanicsReply>& solves);
  // Of the last GrowthReply received (for the summary of a run that stopped mid-step).
  const v1::GrowthStatistics& last_growth() const { return last_growth_; }

 private:
  struct Member {
    Origin origin;
    std::unique_ptr<ServiceLink> link;
    ServiceTime time;
  };
  Member& member(Origin service) { return service == Origin::kGrowth ? growth_ : mechanics_; }
  const Member& member(Origin service) const {
    return service == Origin::kGrowth ? growth_ : mechanics_;
  }
  const Member& member_named(const std::string& name) const;
  v1::Envelope call(Member& to, v1::Envelope request, std::uint32_t step, std::uint32_t iteration);
  [[noreturn]] void rethrow_call_failure(Member& to) const;
  [[noreturn]] void fail(const Member& from, FailureKind kind, const std::string& what) const;
  [[noreturn]] void start_failed(const ServiceFailure& e) const;
  void record(const protocol::WireEvent& e);
  v1::Envelope slimmed(const protocol::WireEvent& e);

  const RunConfig& config_;
  const geometry::HexMesh& mesh_;
  // Declared before the links: ZeroMQ sockets must close before their context, the ipc folder
  // must outlive both, and the trace every message hook.
  std::unique_ptr<protocol::TraceWriter> trace_;
  std::unique_ptr<protocol::TraceWriter> handshake_trace_;  // a resumed run's Init and Restore
  protocol::TraceWriter* recording_ = nullptr;              // the one messages go to now
  SocketDir sockets_;
  zmq::context_t context_;
  Member growth_, mechanics_;
  std::uint32_t last_step_ = 0;
  std::string last_request_ = "init";
  v1::GrowthStatistics last_growth_;
  std::string network_frame_file_;
  // The last recorded step's mechanics reply kinematics: the next GrowthStep's, which a slim
  // trace records as a reference to them.
  std::uint32_t solves_step_ = 0;
  std::vector<v1::Kinematics> solves_;
};

}  // namespace angio::orchestrator
