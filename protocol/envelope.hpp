#pragma once
// The rules every Envelope obeys, in one place: version, kinds, and the checks a receiver makes
// before it trusts a message. Transport code calls these; so do the tests.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "angiocosim/v1/messages.pb.h"

namespace angio::protocol {

namespace v1 = ::angiocosim::v1;

inline constexpr std::uint32_t kProtocolVersion = 1;

// A protocol-level failure with the code the peer will see in its Error reply.
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(v1::ErrorCode code, const std::string& reason)
      : std::runtime_error(reason), code_(code) {}
  v1::ErrorCode code() const { return code_; }

 private:
  v1::ErrorCode code_;
};

// Name of the body kind ("init", "mechanics_solve", ...; "none" when unset), as used by
// angio-trace --kind and in error messages.
std::string body_kind(const v1::Envelope& envelope);
std::string sender_name(v1::Sender sender);

// Parses one wire message. Throws ProtocolError(MALFORMED) for bytes that are not an Envelope or
// carry no body, VERSION_MISMATCH for another protocol version.
v1::Envelope parse_envelope(std::string_view bytes);

// True for the bodies a service accepts as requests.
bool is_request(const v1::Envelope& envelope);

// The body a well-behaved peer answers `request` with (kInitReply for kInit, ...).
v1::Envelope::BodyCase expected_reply(v1::Envelope::BodyCase request);

// Builds an Error envelope body.
v1::Envelope make_error(v1::ErrorCode code, const std::string& reason);

}  // namespace angio::protocol
