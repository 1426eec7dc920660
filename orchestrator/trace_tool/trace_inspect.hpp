#pragma once
// What angio-trace computes, as plain functions so that tests can call them without a process:
// per-step timing summaries, JSON renderings, and field-by-field comparison of messages with
// floating-point tolerances (used by `diff` and `replay`).
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "protocol/trace.hpp"

namespace angio::trace_tool {

namespace v1 = ::angiocosim::v1;

// One request/reply exchange on a channel, paired in trace order.
struct Exchange {
  std::string channel;
  std::string kind;             // request body kind
  std::uint32_t step = 0;
  std::uint32_t iteration = 0;
  std::size_t request_bytes = 0;
  std::size_t reply_bytes = 0;
  double round_trip = 0;        // reply received − request sent (orchestrator clock)
  double compute = 0;           // the service's own compute time
  double transfer() const { return round_trip > compute ? round_trip - compute : 0; }
  bool failed = false;          // the reply was an Error
};

std::vector<Exchange> pair_exchanges(const protocol::Trace& trace);
void print_summary(const protocol::Trace& trace, std::ostream& out);

// The whole trace as one JSON document: {"header": {...}, "records": [{..., "envelope": {...}}]}.
std::string trace_json(const protocol::Trace& trace, bool include_bulk = true);
std::string message_json(const google::protobuf::Message& m);

struct Tolerance {
  double absolute = 0;
  double relative = 0;
  bool within(double a, double b) const;
};

// Per field path (e.g. "mechanics_reply.kinematics.displacement"): the largest differences seen.
struct FieldDifference {
  double max_absolute = 0;
  double max_relative = 0;
  std::size_t values = 0;        // numbers compared
  std::size_t beyond = 0;        // numbers outside the tolerance
  std::string first_mismatch;    // description of the first non-numeric or out-of-tolerance difference
};
using DifferenceReport = std::map<std::string, FieldDifference>;

// Compares two messages of the same type field by field; accumulates into report.
void compare_messages(const google::protobuf::Message& a, const google::protobuf::Message& b,
                      const Tolerance& tol, DifferenceReport& report, const std::string& prefix = "");
bool within_tolerance(const DifferenceReport& report);

// Result of comparing two traces' payloads: empty when they agree within the tolerance.
struct TraceDiff {
  bool identical_bytes = true;     // every payload byte-identical
  std::optional<std::size_t> first_record;  // first record whose payload differs beyond tolerance
  std::string description;
};
TraceDiff diff_traces(const protocol::Trace& a, const protocol::Trace& b, const Tolerance& tol);

}  // namespace angio::trace_tool
