#pragma once
// `angio-trace replay`: send a trace's recorded requests on one channel to a live service (the
// same backend, another build, or a third-party one) and compare its replies with the recorded
// ones, field by field.
#include <string>

#include "orchestrator/trace_tool/trace_inspect.hpp"
#include "protocol/service_client.hpp"

namespace angio::trace_tool {

struct ReplayResult {
  std::size_t requests = 0;
  DifferenceReport differences;  // over all replies, per field path
  std::string failure;           // a call that failed (timeout, error reply); empty when all answered
};

// Replays every recorded request of `channel` in order, Init first. The client must be fresh.
ReplayResult replay(const protocol::Trace& trace, const std::string& channel, protocol::ServiceClient& client,
                    const Tolerance& tol);

void print_replay(const ReplayResult& r, const Tolerance& tol, std::ostream& out);

}  // namespace angio::trace_tool
