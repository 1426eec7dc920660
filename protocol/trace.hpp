#pragma once
// Trace files: the run's whole message history (docs/protocol.md#traces).
//   "ANGIOTR1" | varint len | TraceHeader | (varint len | TraceRecord)*
// The writer flushes every record, so a crash leaves a file readable up to its last whole
// record; the reader stops there and says why.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "protocol/envelope.hpp"

namespace angio::protocol {

inline constexpr char kTraceMagic[] = "ANGIOTR1";  // 8 bytes, no terminator in the file

std::string build_id();

class TraceWriter {
 public:
  TraceWriter(const std::string& path, const v1::TraceHeader& header);  // throws on I/O failure
  // Continues an existing trace (a resumed run): cuts the file to its first `keep_bytes` bytes
  // (header and whole records, as Trace::record_ends gives them) and appends from there.
  static std::unique_ptr<TraceWriter> continue_at(const std::string& path, std::uint64_t keep_bytes);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // Stores the envelope with its Timing moved into the record, so payloads compare byte for byte.
  void write(const std::string& channel, v1::Direction direction, const v1::Envelope& envelope,
             std::size_t wire_bytes, double sent_unix, double received_unix);
  void write(const v1::TraceRecord& record);
  void flush();
  // Bytes in the file so far (magic, header and records): where the next record will start.
  std::uint64_t bytes() const { return bytes_; }

 private:
  explicit TraceWriter(std::string path) : path_(std::move(path)) {}

  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t bytes_ = 0;
};

struct Trace {
  v1::TraceHeader header;
  std::vector<v1::TraceRecord> records;
  bool complete = true;        // false when the file ended inside a record
  std::string problem;         // why it is incomplete (empty when complete)
  std::size_t bytes_read = 0;  // up to the end of the last whole record
  std::size_t header_end = 0;  // where the first record starts
  std::vector<std::size_t> record_ends;  // byte offset after each whole record
};

// Throws std::runtime_error when the file cannot be opened, lacks the magic or the header.
Trace read_trace(const std::string& path);
// The envelope stored in a record (timing restored from the record when restore_timing).
v1::Envelope record_envelope(const v1::TraceRecord& record, bool restore_timing = false);

}  // namespace angio::protocol
