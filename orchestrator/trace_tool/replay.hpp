#pragma once
// `angio-trace replay`: send a trace's recorded requests on one channel to a live service (the
// same backend, another build, or a third-party one) and compare its replies with the recorded
// ones, field by field.
#include <string>
#include <vector>

#include "orchestrator/trace_tool/mesh_transfer.hpp"
#include "orchestrator/trace_tool/trace_inspect.hpp"
#include "protocol/service_client.hpp"
#include "protocol/trace.hpp"

namespace angio::trace_tool {

struct ReplayResult {
  std::size_t requests = 0;
  DifferenceReport differences;  // over all replies, per field path
  std::string failure;           // a call that failed (timeout, error reply); empty when all answered
  double compute_seconds = 0;    // the live replies' own Timing, summed (what the settings cost)
  bool compared = true;          // false on another mesh (--remesh): the replies' sizes differ
};

// Replays every recorded request of `channel` in order, Init first. The client must be fresh.
// `init_settings` ("path=value", e.g. "fibres.quadrature_points=80" or
// "backend_properties.threads=1") change the Init's config of that service first: the same
// recorded path under other settings, which is how a setting's error is measured path by path
// (the differences are then that error, not a failure). Throws std::invalid_argument naming a
// path the config does not have or a value of the wrong type. With `record`, the requests sent
// and the live replies are written as a trace of that channel: replaying another setting against
// it compares the two settings path by path. With `remesh` the requests are rewritten for
// another mesh (mesh_transfer.hpp) and the replies are recorded but not compared.
ReplayResult replay(const protocol::Trace& trace, const std::string& channel, protocol::ServiceClient& client,
                    const Tolerance& tol, const std::vector<std::string>& init_settings = {},
                    protocol::TraceWriter* record = nullptr, Remesher* remesh = nullptr);

void print_replay(const ReplayResult& r, const Tolerance& tol, std::ostream& out);
// The same as one JSON object: requests, failure, the live compute seconds and per field
// values, max_absolute, max_relative, beyond.
std::string replay_json(const ReplayResult& r);

// Sets one field of a config message by its dotted path (reflection), as replay's --set does.
void set_config_field(google::protobuf::Message& config, const std::string& setting);

}  // namespace angio::trace_tool
