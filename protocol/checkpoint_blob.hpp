#pragma once
// A service's state message sealed into a CheckpointBlob (angiocosim/v1/checkpoint.proto) and
// opened again: the bytes of CheckpointReply.state / Restore.state. Opening refuses, with the
// reason, bytes that are not a blob, another service's kind, another format version and a
// payload whose checksum does not match; the services then refuse non-finite values with
// require_finite(). No transport here: the pure libraries use it for their checkpoints.
#include <cstdint>
#include <string>
#include <string_view>

#include <google/protobuf/message_lite.h>
#include <google/protobuf/repeated_field.h>

#include "angiocosim/v1/checkpoint.pb.h"

namespace angio::checkpoint {

struct Format {
  std::string_view kind;  // "angio-mechanics", "angio-growth"
  std::uint32_t version;  // of the payload message
  std::string name() const;  // "kind/version": what CheckpointReply.format says
};

// 64-bit FNV-1a: any single changed byte changes it (each step is a bijection of the hash).
std::uint64_t fnv1a64(std::string_view bytes);

std::string seal(const google::protobuf::MessageLite& state, const Format& format);
// Throws std::invalid_argument("checkpoint: <reason>"); `state` is unspecified then.
void open(const std::string& bytes, const Format& format, google::protobuf::MessageLite& state);

// Checks sealed bytes without opening the payload (the orchestrator, which does not know the
// state messages): a blob of `kind` whose checksum matches. Returns its "kind/version"; throws
// std::invalid_argument("checkpoint: <reason>") otherwise.
std::string check_sealed(const std::string& bytes, std::string_view kind);

// Throws std::invalid_argument naming the field and the first non-finite entry.
void require_finite(const google::protobuf::RepeatedField<double>& values, std::string_view field);
void require_finite(double value, std::string_view field);

}  // namespace angio::checkpoint
