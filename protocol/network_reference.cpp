#include "protocol/network_reference.hpp"

#include <stdexcept>

#include "protocol/checkpoint_blob.hpp"

namespace angio::protocol {

std::uint64_t network_digest(const v1::VesselNetwork& network) {
  return checkpoint::fnv1a64(network.SerializeAsString());
}

v1::NetworkReference network_reference(const v1::VesselNetwork& network, const std::string& file) {
  v1::NetworkReference r;
  r.set_file(file);
  r.set_points(std::uint32_t(network.points_size() / 3));
  r.set_segments(std::uint32_t(network.segments_size() / 2));
  r.set_digest(network_digest(network));
  return r;
}

void slim_network(v1::GrowthReply& reply, const std::string& file) {
  if (!reply.has_network()) return;
  *reply.mutable_network_reference() = network_reference(reply.network(), file);
  reply.clear_network();
}

void restore_network(v1::GrowthReply& reply, v1::VesselNetwork network) {
  const v1::NetworkReference& want = reply.network_reference();
  const v1::NetworkReference got = network_reference(network, want.file());
  if (got.points() != want.points() || got.segments() != want.segments())
    throw std::runtime_error(want.file() + ": " + std::to_string(got.points()) + " points and " +
                             std::to_string(got.segments()) + " segments, the trace says " +
                             std::to_string(want.points()) + " and " + std::to_string(want.segments()));
  if (got.digest() != want.digest())
    throw std::runtime_error(want.file() + ": its network differs from the one the trace recorded (digest)");
  reply.clear_network_reference();
  *reply.mutable_network() = std::move(network);
}

}  // namespace angio::protocol
