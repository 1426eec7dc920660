#include "protocol/trace.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "protocol/transport.hpp"

#ifndef ANGIO_BUILD_ID
#define ANGIO_BUILD_ID "unknown"
#endif

namespace angio::protocol {
namespace {

constexpr std::size_t kMagicSize = sizeof(kTraceMagic) - 1;

void put_varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

// Reads a varint at pos; false when the data ends first (a cut-off file).
bool get_varint(const std::string& data, std::size_t& pos, std::uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (pos >= data.size()) return false;
    const auto byte = static_cast<unsigned char>(data[pos++]);
    v |= std::uint64_t(byte & 0x7f) << shift;
    if (!(byte & 0x80)) return true;
  }
  throw std::runtime_error("trace: varint longer than 64 bits");
}

std::string delimited(const google::protobuf::MessageLite& m) {
  std::string body = m.SerializeAsString(), out;
  put_varint(out, body.size());
  return out + body;
}

}  // namespace

std::string build_id() { return ANGIO_BUILD_ID; }

TraceWriter::TraceWriter(const std::string& path, const v1::TraceHeader& header) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot write trace " + path);
  const std::string bytes = std::string(kTraceMagic, kMagicSize) + delimited(header);
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error("cannot write trace header to " + path);
  bytes_ = bytes.size();
  flush();
}

std::unique_ptr<TraceWriter> TraceWriter::continue_at(const std::string& path, std::uint64_t keep_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error("cannot continue trace " + path + ": " + ec.message());
  if (keep_bytes > size)
    throw std::runtime_error("cannot continue trace " + path + " at byte " + std::to_string(keep_bytes) +
                             ": it has only " + std::to_string(size));
  std::filesystem::resize_file(path, keep_bytes, ec);
  if (ec) throw std::runtime_error("cannot cut trace " + path + ": " + ec.message());
  std::unique_ptr<TraceWriter> writer(new TraceWriter(path));
  writer->file_ = std::fopen(path.c_str(), "ab");
  if (!writer->file_) throw std::runtime_error("cannot append to trace " + path);
  writer->bytes_ = keep_bytes;
  return writer;
}

TraceWriter::~TraceWriter() {
  if (file_) std::fclose(file_);
}

void TraceWriter::write(const std::string& channel, v1::Direction direction, const v1::Envelope& envelope,
                        std::size_t wire_bytes, double sent_unix, double received_unix) {
  v1::TraceRecord record;
  record.set_channel(channel);
  record.set_direction(direction);
  *record.mutable_timing() = envelope.timing();
  v1::Envelope payload = envelope;
  payload.clear_timing();
  record.set_envelope(payload.SerializeAsString());
  record.set_sent_unix(sent_unix);
  record.set_received_unix(received_unix);
  record.set_wire_bytes(wire_bytes);
  write(record);
}

void TraceWriter::write(const v1::TraceRecord& record) {
  const std::string bytes = delimited(record);
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error("cannot append to trace " + path_);
  bytes_ += bytes.size();
  flush();  // a crash must leave every finished record on disk
}

void TraceWriter::flush() { std::fflush(file_); }

Trace read_trace(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open trace " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  if (data.size() < kMagicSize || data.compare(0, kMagicSize, kTraceMagic, kMagicSize) != 0)
    throw std::runtime_error(path + ": not an angiocosim trace (no ANGIOTR1 magic)");
  Trace trace;
  std::size_t pos = kMagicSize;
  std::uint64_t length = 0;
  if (!get_varint(data, pos, length) || pos + length > data.size() ||
      !trace.header.ParseFromArray(data.data() + pos, static_cast<int>(length)))
    throw std::runtime_error(path + ": trace header is missing or damaged");
  pos += length;
  trace.bytes_read = pos;
  trace.header_end = pos;
  while (pos < data.size()) {
    const std::size_t start = pos;
    v1::TraceRecord record;
    const bool whole = get_varint(data, pos, length) && pos + length <= data.size();
    if (!whole || !record.ParseFromArray(data.data() + pos, static_cast<int>(length))) {
      trace.complete = false;
      trace.problem = "record " + std::to_string(trace.records.size() + 1) + " at byte " + std::to_string(start) +
                      (whole ? " does not parse" : " is cut off (" + std::to_string(data.size() - start) + " bytes left)") +
                      "; read " + std::to_string(trace.records.size()) + " whole records";
      break;
    }
    pos += length;
    trace.bytes_read = pos;
    trace.record_ends.push_back(pos);
    trace.records.push_back(std::move(record));
  }
  return trace;
}

v1::Envelope record_envelope(const v1::TraceRecord& record, bool restore_timing) {
  v1::Envelope e;
  if (!e.ParseFromString(record.envelope())) throw std::runtime_error("trace record holds a damaged envelope");
  if (restore_timing) *e.mutable_timing() = record.timing();
  return e;
}

}  // namespace angio::protocol
