#pragma once
// The server half of the protocol, for any service (growth, mechanics, a third-party backend).
//
// Call order a service sees through its handler: Init first (exactly once), then any mix of its
// work requests (GrowthStep or MechanicsSolve), Checkpoint and Restore, and finally Shutdown.
// The host enforces what does not depend on the physics:
//   * malformed bytes, another protocol version, a non-request body  -> Error reply, keep serving;
//   * anything before Init                                            -> Error NOT_INITIALISED;
//   * a run id other than Init's, or a step lower than the last one   -> Error WRONG_STEP;
//   * the handler throws ProtocolError                                -> Error with its code;
//   * the handler throws anything else                                -> Error INTERNAL.
// While the handler works, the host sends Heartbeat envelopes every heartbeat_interval so that
// the orchestrator can tell a long solve from a hung process. Shutdown is passed to the handler
// (to release resources), answered with ShutdownReply, and run_service returns.
#include <functional>
#include <string>
#include <vector>

#include "protocol/envelope.hpp"
#include "protocol/resource_limits.hpp"
#include "protocol/transport.hpp"

namespace angio::protocol {

struct ServiceOptions {
  std::string endpoint = "tcp://127.0.0.1:5600";  // bound by the service
  v1::Sender sender = v1::SENDER_UNSPECIFIED;      // who this service is
  double heartbeat_interval_seconds = 0.5;
  CurveKeys curve;                                 // server_secret set = CURVE server
  // With CURVE: the public keys of the clients admitted (a ZAP allow-list); empty = any client
  // that knows the server's public key (encrypted, the server authenticated, the client not).
  std::vector<std::string> authorized_clients;
  bool allow_non_loopback = false;                 // refuse 0.0.0.0 etc. unless asked for
  // Larger incoming frames are dropped unread (ZMQ_MAXMSGSIZE); a larger reply becomes an Error.
  // The orchestrator passes protocol::message_size_cap() of its mesh to the services it spawns.
  std::uint64_t max_message_bytes = kDefaultMessageCapBytes;
  // Write the actually bound endpoint (useful with tcp://127.0.0.1:* ) to this file, if set.
  std::string endpoint_file;
  // The name in the service's log lines on stderr (listening, sessions, refusals, exit).
  std::string program = "service";
};

// Takes a validated request, returns the reply envelope with its body set (the host fills the
// header). Report progress for heartbeats with the `activity` callback, if wanted.
using RequestHandler =
    std::function<v1::Envelope(const v1::Envelope& request, const std::function<void(std::string)>& activity)>;

// Serves until Shutdown. Returns 0 after a clean shutdown; throws std::runtime_error when the
// socket cannot be bound.
int run_service(const ServiceOptions& options, const RequestHandler& handler);

// Parses the command-line of a service executable: --bind ENDPOINT [--endpoint-file F]
// [--heartbeat SECONDS] [--max-message-bytes N] [--allow-remote]
// [--curve-secret-file F [--curve-authorized-keys F]].
// Shared so that every service
// (and every third-party backend built on this library) takes the same flags.
ServiceOptions parse_service_command_line(int argc, char** argv, v1::Sender sender,
                                          const std::string& program);

}  // namespace angio::protocol
