#include "protocol/checkpoint_blob.hpp"

#include <cmath>
#include <stdexcept>

namespace angio::checkpoint {

namespace v1 = ::angiocosim::v1;

namespace {
[[noreturn]] void refuse(const std::string& reason) { throw std::invalid_argument("checkpoint: " + reason); }
}  // namespace

std::string Format::name() const { return std::string(kind) + "/" + std::to_string(version); }

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // the FNV offset basis
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;  // the FNV prime
  }
  return h;
}

std::string seal(const google::protobuf::MessageLite& state, const Format& format) {
  v1::CheckpointBlob blob;
  blob.set_kind(std::string(format.kind));
  blob.set_format_version(format.version);
  std::string payload;
  if (!state.SerializeToString(&payload)) throw std::runtime_error("checkpoint: the state did not serialise");
  blob.set_checksum(fnv1a64(payload));
  blob.set_payload(std::move(payload));
  return blob.SerializeAsString();
}

void open(const std::string& bytes, const Format& format, google::protobuf::MessageLite& state) {
  v1::CheckpointBlob blob;
  if (!blob.ParseFromString(bytes)) refuse("not a checkpoint (truncated or corrupt bytes)");
  if (blob.kind() != format.kind)
    refuse("a '" + blob.kind() + "' state, this service reads '" + std::string(format.kind) + "'");
  if (blob.format_version() != format.version)
    refuse("format version " + std::to_string(blob.format_version()) + ", this build reads only " + format.name());
  if (fnv1a64(blob.payload()) != blob.checksum()) refuse("checksum mismatch: the state is corrupt");
  if (!state.ParseFromString(blob.payload())) refuse("the payload is not a " + format.name() + " state");
}

std::string check_sealed(const std::string& bytes, std::string_view kind) {
  v1::CheckpointBlob blob;
  if (!blob.ParseFromString(bytes)) refuse("not a checkpoint (truncated or corrupt bytes)");
  if (blob.kind() != kind) refuse("a '" + blob.kind() + "' state where '" + std::string(kind) + "' was expected");
  if (fnv1a64(blob.payload()) != blob.checksum()) refuse("checksum mismatch: the state is corrupt");
  return Format{kind, blob.format_version()}.name();
}

void require_finite(const google::protobuf::RepeatedField<double>& values, std::string_view field) {
  for (int i = 0; i < values.size(); ++i)
    if (!std::isfinite(values.Get(i))) refuse(std::string(field) + "[" + std::to_string(i) + "] is not finite");
}

void require_finite(double value, std::string_view field) {
  if (!std::isfinite(value)) refuse(std::string(field) + " is not finite");
}

}  // namespace angio::checkpoint
