#pragma once
// Parameters from their one home, the ParameterSpec option on each config field
// (angiocosim/v1/parameter_options.proto). Everything here works by reflection on the
// descriptors, so adding an annotated field to messages.proto is all it takes to give it a
// default, a validated range, a YAML key and a line in docs/parameters.md.
//
// The orchestrator calls validate_parameters() after reading the YAML (and adds file:line:column);
// each service calls it again at Init on what arrived (and answers INVALID_ARGUMENT). Both use this
// code, so the two can never disagree about what is valid.
#include <google/protobuf/message.h>

#include <string>
#include <vector>

#include "angiocosim/v1/parameter_options.pb.h"

namespace angio::protocol {

namespace pb = google::protobuf;

// The spec of one field (an empty spec when the field has no annotation).
const ::angiocosim::v1::ParameterSpec& parameter_spec(const pb::FieldDescriptor& field);

// Sets every annotated field of `message` (and of its sub-messages) to its declared default.
void fill_defaults(pb::Message& message);

template <class Message>
Message with_defaults() {
  Message m;
  fill_defaults(m);
  return m;
}

struct ParameterProblem {
  std::string path;    // dotted YAML path, e.g. "mechanics.matrix.poisson_ratio" or "...ramp[3]"
  std::string reason;  // e.g. "must be in [0, 0.5) (got -0.2)"
  std::string text() const { return path + ": " + reason; }
};

// Every problem of `message` whose dotted path is `path`: non-finite numbers, values outside the
// declared range, repeated fields of the wrong length, unknown enum numbers, and the cross-field
// rules of the message types (parameter_rules.cpp). Empty = valid.
std::vector<ParameterProblem> validate_parameters(const pb::Message& message, const std::string& path);

// What a service does at Init: throws ProtocolError(INVALID_ARGUMENT) naming every problem
// ("mechanics.matrix.poisson_ratio: must be in [0, 0.5) (got -0.2)"; several joined by "; ").
void require_valid_parameters(const pb::Message& message, const std::string& path);

// Sets one scalar field from its text form (a number, true/false, an enum name in any case, a
// string); returns the problem at `path` when the text does not parse as that type.
std::vector<ParameterProblem> set_parameter_from_text(pb::Message& message, const pb::FieldDescriptor& field,
                                                      const std::string& text, const std::string& path);
// The text form of a scalar field (numbers shortest round-trip, enums in lower case).
std::string parameter_text(const pb::Message& message, const pb::FieldDescriptor& field);

// "must be > 0", "must be in [0, 0.5)", or "" for an unbounded field.
std::string describe_range(const ::angiocosim::v1::ParameterSpec& spec);

// A number as the messages print it: shortest round-trip form.
std::string format_number(double v);

// One row of the parameter reference.
struct ParameterEntry {
  std::string path;
  std::string type;     // "number", "integer", "true/false", "list of 6 numbers", enum values
  std::string default_text;
  std::string range;    // describe_range(), or ""
  std::string unit, symbol, equation, help;
  ::angiocosim::v1::ParameterOwner owner;
  const pb::FieldDescriptor* field;  // the leaf field
};

// Every user-visible leaf parameter of a message type under `path`, in field order.
std::vector<ParameterEntry> list_parameters(const pb::Descriptor& type, const std::string& path);

// The reference of the given config sections (YAML key, message type), as Markdown tables;
// docs/parameters.md is this text for angio-run's sections.
struct ParameterSection {
  std::string key;
  const pb::Descriptor* type;
  std::string title;
};
std::string parameter_reference_markdown(const std::vector<ParameterSection>& sections);

}  // namespace angio::protocol
