#include "protocol/trace.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "protocol/checkpoint_blob.hpp"
#include "protocol/transport.hpp"

#include "angio_build_id.hpp"  // generated at build time: cmake/BuildId.cmake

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

// The checksum field (number 8 of TraceRecord, 7 of TraceHeader; wire type 1, fixed64) appended
// after the message's bytes: protobuf reads fields in any order, so the message parses with it.
constexpr std::size_t kChecksumFieldSize = 9;  // tag byte + 8 bytes

std::string with_checksum(std::string bytes, std::uint32_t field) {
  const std::uint64_t h = checkpoint::fnv1a64(bytes);
  bytes.push_back(static_cast<char>(field << 3 | 1));
  for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<char>(h >> (8 * i)));
  return bytes;
}

// Whether `bytes` end with the checksum field of `field` that matches the bytes before it.
bool checksum_matches(std::string_view bytes, std::uint32_t field) {
  if (bytes.size() < kChecksumFieldSize) return false;
  const std::size_t body = bytes.size() - kChecksumFieldSize;
  if (static_cast<unsigned char>(bytes[body]) != (field << 3 | 1)) return false;
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= std::uint64_t(static_cast<unsigned char>(bytes[body + 1 + i])) << (8 * i);
  return stored == checkpoint::fnv1a64(bytes.substr(0, body));
}

constexpr std::uint32_t kHeaderChecksumField = 7, kRecordChecksumField = 8;

std::string delimited(const std::string& body) {
  std::string out;
  put_varint(out, body.size());
  return out + body;
}

// Reads the file whole; a trace is a regular file (a device such as /dev/zero would never end).
std::string read_regular_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (!std::filesystem::exists(path, ec)) throw std::runtime_error("cannot open trace " + path + ": no such file");
    throw std::runtime_error(path + ": not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open trace " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string record_problem(std::size_t index, std::size_t start, const std::string& what) {
  return "record " + std::to_string(index + 1) + " at byte " + std::to_string(start) + " " + what + "; read " +
         std::to_string(index) + " whole records";
}

void incomplete(Trace& trace, const std::string& problem) {
  trace.complete = false;
  trace.problem = problem;
}

// The length of the record at `pos`, moving `pos` past it; false when the file ends first.
bool record_length(const std::string& data, std::size_t& pos, std::uint64_t& length) {
  try {
    return get_varint(data, pos, length) && length <= data.size() - pos;
  } catch (const std::runtime_error&) {
    return false;  // a length of more than 64 bits: a damaged byte
  }
}

// The records from `pos` to the end record. The first one cut off or damaged ends the reading,
// named by its byte offset; so does a file without the end record.
void read_records(const std::string& data, std::size_t pos, Trace& trace) {
  while (pos < data.size()) {
    const std::size_t start = pos, index = trace.records.size();
    if (trace.ended)
      return incomplete(trace, "bytes after the end record, from byte " + std::to_string(start));
    std::uint64_t length = 0;
    if (!record_length(data, pos, length))
      return incomplete(trace, record_problem(index, start, "is cut off or its length is damaged (" +
                                                                 std::to_string(data.size() - start) + " bytes left)"));
    const std::string_view bytes(data.data() + pos, length);
    v1::TraceRecord record;
    if (!checksum_matches(bytes, kRecordChecksumField) || !record.ParseFromArray(bytes.data(), int(bytes.size())))
      return incomplete(trace, record_problem(index, start, "is damaged (checksum mismatch)"));
    pos += length;
    trace.bytes_read = pos;
    if (record.has_end()) {
      trace.ended = true;
      trace.end = record.end();
      continue;
    }
    trace.record_ends.push_back(pos);
    trace.records.push_back(std::move(record));
  }
  if (!trace.ended)
    return incomplete(trace, "no end record after " + std::to_string(trace.records.size()) + " records (byte " +
                                 std::to_string(pos) + "): the trace was cut off (its run was killed, or is still going)");
  if (trace.end.records() != trace.records.size())
    incomplete(trace, "the end record counts " + std::to_string(trace.end.records()) + " records, the trace holds " +
                          std::to_string(trace.records.size()));
}

}  // namespace

std::string build_id() { return ANGIO_BUILD_ID; }

TraceWriter::TraceWriter(const std::string& path, const v1::TraceHeader& header) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw TraceWriteError("cannot write trace " + path + ": " + std::strerror(errno));
  try {
    append(std::string(kTraceMagic, kMagicSize) +
           delimited(with_checksum(header.SerializeAsString(), kHeaderChecksumField)));
  } catch (const TraceWriteError&) {
    std::fclose(std::exchange(file_, nullptr));  // no destructor runs for a constructor that throws
    throw;
  }
}

std::unique_ptr<TraceWriter> TraceWriter::continue_at(const std::string& path, std::uint64_t keep_bytes) {
  const Trace kept = read_trace(path);
  const auto cut = std::find(kept.record_ends.begin(), kept.record_ends.end(), keep_bytes);
  if (keep_bytes != kept.header_end && cut == kept.record_ends.end())
    throw std::runtime_error("cannot continue trace " + path + " at byte " + std::to_string(keep_bytes) +
                             ": not the end of a whole record");
  std::error_code ec;
  std::filesystem::resize_file(path, keep_bytes, ec);
  if (ec) throw std::runtime_error("cannot cut trace " + path + ": " + ec.message());
  std::unique_ptr<TraceWriter> writer(new TraceWriter(path));
  writer->file_ = std::fopen(path.c_str(), "ab");
  if (!writer->file_) throw TraceWriteError("cannot append to trace " + path + ": " + std::strerror(errno));
  writer->bytes_ = keep_bytes;
  writer->records_ = cut == kept.record_ends.end() ? 0 : std::uint64_t(cut - kept.record_ends.begin()) + 1;
  return writer;
}

TraceWriter::~TraceWriter() {
  if (file_) std::fclose(file_);  // a trace not finished: its end record is missing, as it should be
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
  v1::TraceRecord unsealed = record;
  unsealed.clear_checksum();
  append(delimited(with_checksum(unsealed.SerializeAsString(), kRecordChecksumField)));
  ++records_;
}

void TraceWriter::finish(const std::string& reason) {
  if (!file_) fail("finished twice");
  v1::TraceRecord last;
  last.mutable_end()->set_records(records_);
  last.mutable_end()->set_reason(reason);
  append(delimited(with_checksum(last.SerializeAsString(), kRecordChecksumField)));
  std::FILE* file = std::exchange(file_, nullptr);
  if (std::fclose(file) != 0) fail("cannot close");
}

// Every record is flushed at once: a crash must leave every finished record on disk, and a full
// disk must fail the run at the record that did not fit.
void TraceWriter::append(const std::string& bytes) {
  if (!failure_.empty()) throw TraceWriteError(failure_);
  if (!file_) fail("cannot append after the end record");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("cannot append");
  flush();
  bytes_ += bytes.size();
}

void TraceWriter::flush() {
  if (file_ && std::fflush(file_) != 0) fail("cannot flush");
}

void TraceWriter::fail(const std::string& what) {
  if (failure_.empty()) failure_ = "trace " + path_ + ": " + what + ": " + std::strerror(errno);
  throw TraceWriteError(failure_);
}

Trace read_trace(const std::string& path) {
  const std::string data = read_regular_file(path);
  if (data.size() < kMagicSize || data.compare(0, kMagicSize, kTraceMagic, kMagicSize) != 0)
    throw std::runtime_error(path + ": not an angiocosim trace (no ANGIOTR1 magic)");
  Trace trace;
  std::size_t pos = kMagicSize;
  std::uint64_t length = 0;
  if (!get_varint(data, pos, length) || pos + length > data.size() ||
      !trace.header.ParseFromArray(data.data() + pos, static_cast<int>(length)))
    throw std::runtime_error(path + ": trace header is missing or damaged");
  if (!checksum_matches(std::string_view(data).substr(pos, length), kHeaderChecksumField))
    throw std::runtime_error(path + ": trace header at byte " + std::to_string(kMagicSize) +
                             " is damaged (checksum mismatch; or a trace of an older build)");
  pos += length;
  trace.bytes_read = pos;
  trace.header_end = pos;
  read_records(data, pos, trace);
  return trace;
}

v1::Envelope record_envelope(const v1::TraceRecord& record, bool restore_timing) {
  v1::Envelope e;
  if (!e.ParseFromString(record.envelope())) throw std::runtime_error("trace record holds a damaged envelope");
  if (restore_timing) *e.mutable_timing() = record.timing();
  return e;
}

}  // namespace angio::protocol
