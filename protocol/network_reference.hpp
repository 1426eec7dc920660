#pragma once
// Slim traces (docs/protocol.md#traces): a GrowthReply's network is the largest thing a run sends
// (tens of MB at day 6) and the run's .vtp frame already holds it, so the trace keeps a
// NetworkReference instead: the frame file, the counts and a digest of the exact values.
// The digest is FNV-1a 64 over the VesselNetwork's serialised bytes; a network rebuilt from the
// frame file with the same values serialises to the same bytes (packed fields, no maps).
#include <cstdint>
#include <string>

#include "protocol/envelope.hpp"

namespace angio::protocol {

std::uint64_t network_digest(const v1::VesselNetwork& network);
v1::NetworkReference network_reference(const v1::VesselNetwork& network, const std::string& file);

// Moves `reply`'s network out: clears it and sets network_reference (file relative to the run
// directory). No-op for a reply without a network.
void slim_network(v1::GrowthReply& reply, const std::string& file);

// Puts `network` back in place of reply's reference after checking the counts and the digest;
// throws std::runtime_error naming the file and what differs.
void restore_network(v1::GrowthReply& reply, v1::VesselNetwork network);

}  // namespace angio::protocol
