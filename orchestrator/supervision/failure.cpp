#include "orchestrator/supervision/failure.hpp"

namespace angio::orchestrator {

const char* origin_name(Origin origin) {
  switch (origin) {
    case Origin::kGrowth: return "growth";
    case Origin::kMechanics: return "mechanics";
    case Origin::kOrchestrator: return "orchestrator";
  }
  return "orchestrator";
}

const char* failure_kind_name(FailureKind kind) {
  switch (kind) {
    case FailureKind::kNotStarted: return "not_started";
    case FailureKind::kDied: return "died";
    case FailureKind::kTimeout: return "timeout";
    case FailureKind::kProtocolError: return "protocol_error";
    case FailureKind::kErrorReply: return "error_reply";
    case FailureKind::kSolveFailed: return "solve_failed";
    case FailureKind::kInvalidReply: return "invalid_reply";
    case FailureKind::kTransport: return "transport";
    case FailureKind::kInternal: return "internal";
  }
  return "internal";
}

}  // namespace angio::orchestrator
