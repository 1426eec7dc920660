#include "protocol/envelope.hpp"

namespace angio::protocol {

std::string body_kind(const v1::Envelope& e) {
  using B = v1::Envelope::BodyCase;
  switch (e.body_case()) {
    case B::kInit: return "init";
    case B::kInitReply: return "init_reply";
    case B::kGrowthStep: return "growth_step";
    case B::kGrowthReply: return "growth_reply";
    case B::kMechanicsSolve: return "mechanics_solve";
    case B::kMechanicsReply: return "mechanics_reply";
    case B::kCheckpoint: return "checkpoint";
    case B::kCheckpointReply: return "checkpoint_reply";
    case B::kRestore: return "restore";
    case B::kRestoreReply: return "restore_reply";
    case B::kHeartbeat: return "heartbeat";
    case B::kError: return "error";
    case B::kShutdown: return "shutdown";
    case B::kShutdownReply: return "shutdown_reply";
    case B::BODY_NOT_SET: break;
  }
  return "none";
}

std::string sender_name(v1::Sender s) {
  switch (s) {
    case v1::ORCHESTRATOR: return "orchestrator";
    case v1::GROWTH: return "growth";
    case v1::MECHANICS: return "mechanics";
    default: return "unspecified";
  }
}

v1::Envelope parse_envelope(std::string_view bytes) {
  v1::Envelope e;
  if (bytes.empty()) throw ProtocolError(v1::MALFORMED, "empty message");
  if (!e.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    throw ProtocolError(v1::MALFORMED,
                        "message of " + std::to_string(bytes.size()) + " bytes is not a v1 Envelope");
  // Version first: a future version may well have bodies we cannot see.
  if (e.protocol_version() != kProtocolVersion)
    throw ProtocolError(v1::VERSION_MISMATCH, "protocol version " + std::to_string(e.protocol_version()) +
                                                  ", this peer speaks " + std::to_string(kProtocolVersion));
  if (e.body_case() == v1::Envelope::BODY_NOT_SET)
    throw ProtocolError(v1::MALFORMED, "envelope carries no body (unknown message kind?)");
  return e;
}

bool is_request(const v1::Envelope& e) {
  using B = v1::Envelope::BodyCase;
  switch (e.body_case()) {
    case B::kInit:
    case B::kGrowthStep:
    case B::kMechanicsSolve:
    case B::kCheckpoint:
    case B::kRestore:
    case B::kShutdown: return true;
    default: return false;
  }
}

v1::Envelope::BodyCase expected_reply(v1::Envelope::BodyCase request) {
  using B = v1::Envelope::BodyCase;
  switch (request) {
    case B::kInit: return B::kInitReply;
    case B::kGrowthStep: return B::kGrowthReply;
    case B::kMechanicsSolve: return B::kMechanicsReply;
    case B::kCheckpoint: return B::kCheckpointReply;
    case B::kRestore: return B::kRestoreReply;
    case B::kShutdown: return B::kShutdownReply;
    default: return B::BODY_NOT_SET;
  }
}

v1::Envelope make_error(v1::ErrorCode code, const std::string& reason) {
  v1::Envelope e;
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_reason(reason);
  return e;
}

}  // namespace angio::protocol
