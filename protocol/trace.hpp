#pragma once
// Trace files: the run's whole message history (docs/protocol.md#traces).
//   "ANGIOTR1" | varint len | TraceHeader | (varint len | TraceRecord)*
// The writer flushes every record, so a crash leaves a file readable up to its last whole
// record; the reader stops there and says why.
#include <cstdio>
#include <string>
#include <vector>

#include "protocol/envelope.hpp"

namespace angio::protocol {

inline constexpr char kTraceMagic[] = "ANGIOTR1";  // 8 bytes, no terminator in the file

std::string build_id();

class TraceWriter {
 public:
  TraceWriter(const std::string& path, const v1::TraceHeader& header);  // throws on I/O failure
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // Stores the envelope with its Timing moved into the record, so payloads compare byte for byte.
  void write(const std::string& channel, v1::Direction direction, const v1::Envelope& envelope,
             std::size_t wire_bytes, double sent_unix, double received_unix);
  void write(const v1::TraceRecord& record);
  void flush();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

struct Trace {
  v1::TraceHeader header;
  std::vector<v1::TraceRecord> records;
  bool complete = true;        // false when the file ended inside a record
  std::string problem;         // why it is incomplete (empty when complete)
  std::size_t bytes_read = 0;  // up to the end of the last whole record
};

// Throws std::runtime_error when the file cannot be opened, lacks the magic or the header.
Trace read_trace(const std::string& path);
// The envelope stored in a record (timing restored from the record when restore_timing).
v1::Envelope record_envelope(const v1::TraceRecord& record, bool restore_timing = false);

}  // namespace angio::protocol
