#include "orchestrator/trace_tool/replay.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <nlohmann/json.hpp>

#include <charconv>
#include <iomanip>
#include <optional>
#include <stdexcept>

#include "protocol/kinematics_reference.hpp"
#include "protocol/network_reference.hpp"

namespace angio::trace_tool {

namespace {

// A slim trace's GrowthStep names the mechanics replies of a step, recorded before it (just
// before: the scan goes back until an earlier step's mechanics record): their fold is its
// kinematics.
void restore_kinematics(const protocol::Trace& trace, std::size_t before, v1::GrowthStep& request) {
  const std::uint32_t step = request.kinematics_reference().step();
  std::vector<v1::Kinematics> kept;  // latest first
  for (std::size_t j = before; j-- > 0;) {
    const auto& r = trace.records[j];
    if (r.channel() != "mechanics") continue;
    v1::Envelope e = protocol::record_envelope(r);
    if (e.step() < step) break;
    if (r.direction() == v1::REPLY && e.has_mechanics_reply() && e.step() == step)
      kept.push_back(std::move(*e.mutable_mechanics_reply()->mutable_kinematics()));
  }
  std::vector<const v1::Kinematics*> solves;
  for (auto k = kept.rbegin(); k != kept.rend(); ++k) solves.push_back(&*k);
  protocol::restore_kinematics(request, solves);
}

// The Init's config of the replayed service, with the settings applied.
void apply_settings(v1::Envelope& init, const std::string& channel, const std::vector<std::string>& settings) {
  if (settings.empty()) return;
  if (!init.has_init()) throw std::invalid_argument("replay --set: the trace's first request is no Init");
  google::protobuf::Message* config = channel == "mechanics" ? static_cast<google::protobuf::Message*>(init.mutable_init()->mutable_mechanics())
                                                             : init.mutable_init()->mutable_growth();
  for (const auto& s : settings) set_config_field(*config, s);
}

}  // namespace

namespace {

namespace pb = google::protobuf;

// A named engine knob (BackendProperty name/value): replaced, or added when absent.
void set_backend_property(pb::Message& m, const pb::FieldDescriptor* f, const std::string& knob, const std::string& value) {
  const pb::Reflection* r = m.GetReflection();
  pb::Message* p = nullptr;
  for (int i = 0; i < r->FieldSize(m, f) && !p; ++i) {
    pb::Message* q = r->MutableRepeatedMessage(&m, f, i);
    if (q->GetReflection()->GetString(*q, q->GetDescriptor()->FindFieldByName("name")) == knob) p = q;
  }
  if (!p) {
    p = r->AddMessage(&m, f);
    p->GetReflection()->SetString(p, p->GetDescriptor()->FindFieldByName("name"), knob);
  }
  p->GetReflection()->SetString(p, p->GetDescriptor()->FindFieldByName("value"), value);
}

// The whole text as a number of type T, or nothing ("1e-8x", "-1" for an unsigned: nothing).
template <typename T>
std::optional<T> whole_number(const std::string& text) {
  T v{};
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

void set_scalar(pb::Message& m, const pb::FieldDescriptor* f, const std::string& path, const std::string& value) {
  const pb::Reflection* r = m.GetReflection();
  const auto bad = [&] { return std::invalid_argument("--set " + path + ": '" + value + "' is not a " + f->cpp_type_name()); };
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      if (auto v = whole_number<double>(value)) return r->SetDouble(&m, f, *v);
      throw bad();
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      if (auto v = whole_number<std::uint32_t>(value)) return r->SetUInt32(&m, f, *v);
      throw bad();
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      if (auto v = whole_number<std::uint64_t>(value)) return r->SetUInt64(&m, f, *v);
      throw bad();
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      if (value != "true" && value != "false") throw bad();
      return r->SetBool(&m, f, value == "true");
    case pb::FieldDescriptor::CPPTYPE_STRING: return r->SetString(&m, f, value);
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      std::string upper = value;
      for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
      const pb::EnumValueDescriptor* e = f->enum_type()->FindValueByName(upper);
      if (!e) throw bad();
      return r->SetEnum(&m, f, e);
    }
    default: throw std::invalid_argument("--set " + path + ": '" + f->name() + "' cannot be set from the command line");
  }
}

}  // namespace

// Walks the dotted path through the sections; the last part is a scalar field, or after
// backend_properties the name of a knob.
void set_config_field(google::protobuf::Message& config, const std::string& setting) {
  const auto eq = setting.find('=');
  if (eq == std::string::npos) throw std::invalid_argument("--set " + setting + ": expected path=value");
  const std::string path = setting.substr(0, eq), value = setting.substr(eq + 1);
  pb::Message* m = &config;
  for (std::size_t start = 0;;) {
    const auto dot = path.find('.', start);
    const std::string name = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const pb::FieldDescriptor* f = m->GetDescriptor()->FindFieldByName(name);
    if (!f) throw std::invalid_argument("--set " + path + ": " + m->GetDescriptor()->name() + " has no field '" + name + "'");
    if (f->name() == "backend_properties" && dot != std::string::npos)
      return set_backend_property(*m, f, path.substr(dot + 1), value);
    if (dot == std::string::npos) return set_scalar(*m, f, path, value);
    if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE || f->is_repeated())
      throw std::invalid_argument("--set " + path + ": '" + name + "' is no section");
    m = m->GetReflection()->MutableMessage(m, f);
    start = dot + 1;
  }
}

ReplayResult replay(const protocol::Trace& trace, const std::string& channel, protocol::ServiceClient& client,
                    const Tolerance& tol, const std::vector<std::string>& init_settings,
                    protocol::TraceWriter* record, Remesher* remesh) {
  ReplayResult result;
  result.compared = remesh == nullptr;
  const auto& records = trace.records;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].channel() != channel || records[i].direction() != v1::REQUEST) continue;
    v1::Envelope request = protocol::record_envelope(records[i]);
    if (result.requests == 0) apply_settings(request, channel, init_settings);
    if (remesh) remesh->rewrite(request);
    if (request.growth_step().has_kinematics_reference()) {
      try {
        restore_kinematics(trace, i, *request.mutable_growth_step());
      } catch (const std::exception& e) {
        result.failure = "request " + std::to_string(result.requests + 1) + " (growth_step, step " +
                         std::to_string(request.step()) + "): " + e.what();
        return result;
      }
    }
    // The recorded answer is the next record on the same channel.
    std::size_t j = i + 1;
    while (j < records.size() && records[j].channel() != channel) ++j;
    const bool recorded_reply = j < records.size() && records[j].direction() == v1::REPLY;
    ++result.requests;
    v1::Envelope reply;
    try {
      reply = client.call(request, request.step(), request.iteration());
    } catch (const protocol::RemoteError& e) {
      reply.set_step(request.step());
      *reply.mutable_error() = e.error();
    } catch (const std::exception& e) {
      result.failure = "request " + std::to_string(result.requests) + " (" + protocol::body_kind(request) + ", step " +
                       std::to_string(request.step()) + "): " + e.what();
      return result;
    }
    result.compute_seconds += reply.timing().compute_seconds();
    if (record) {
      record->write(channel, v1::REQUEST, request, 0, 0, 0);
      record->write(channel, v1::REPLY, reply, 0, 0, 0);
    }
    if (!recorded_reply || !result.compared) continue;  // cut off, or another mesh: nothing to compare with
    const v1::Envelope expected = protocol::record_envelope(records[j]);
    // A slim trace kept the network as a reference (counts, digest): compare the live one so.
    if (expected.growth_reply().has_network_reference() && reply.has_growth_reply())
      protocol::slim_network(*reply.mutable_growth_reply(), expected.growth_reply().network_reference().file());
    compare_messages(expected, reply, tol, result.differences);
  }
  return result;
}

std::string replay_json(const ReplayResult& r) {
  nlohmann::json fields = nlohmann::json::object();
  for (const auto& [path, d] : r.differences)
    fields[path] = {{"values", d.values}, {"max_absolute", d.max_absolute}, {"max_relative", d.max_relative},
                    {"beyond", d.beyond}};
  return nlohmann::json{{"requests", r.requests},
                        {"failure", r.failure},
                        {"compute_seconds", r.compute_seconds},
                        {"compared", r.compared},
                        {"fields", fields}}
      .dump();
}

void print_replay(const ReplayResult& r, const Tolerance& tol, std::ostream& out) {
  out << "replayed " << r.requests << " requests" << (r.compared ? "" : " on another mesh (replies recorded, not compared)") << "\n";
  if (!r.failure.empty()) out << "FAILED: " << r.failure << "\n";
  out << std::left << std::setw(58) << "field" << std::right << std::setw(10) << "values" << std::setw(14)
      << "max |diff|" << std::setw(14) << "max rel" << std::setw(8) << "beyond\n";
  for (const auto& [path, d] : r.differences) {
    if (path.find(".run_id") != std::string::npos || path == "sequence") continue;
    out << std::left << std::setw(58) << path << std::right << std::setw(10) << d.values << std::setw(14)
        << std::setprecision(3) << std::scientific << d.max_absolute << std::setw(14) << d.max_relative
        << std::setw(7) << d.beyond << "\n";
    if (!d.first_mismatch.empty()) out << "    first: " << d.first_mismatch << "\n";
  }
  // A service that did not answer is not a difference: nothing after that request was compared.
  const char* verdict = !r.failure.empty()                 ? "replay INCOMPLETE: the service did not answer"
                        : within_tolerance(r.differences) ? "replay matches"
                                                          : "replay DIFFERS";
  out << std::defaultfloat << verdict << " (atol " << tol.absolute << ", rtol " << tol.relative << ")\n";
}

}  // namespace angio::trace_tool
