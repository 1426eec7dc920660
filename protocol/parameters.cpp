#include "protocol/parameters.hpp"

#include <google/protobuf/descriptor.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include "protocol/envelope.hpp"
#include "protocol/parameter_rules.hpp"

namespace angio::protocol {
namespace {

namespace v1 = ::angiocosim::v1;
using FD = pb::FieldDescriptor;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// A default that does not parse is a mistake in messages.proto; the defaults test catches it.
[[noreturn]] void bad_default(const FD& f, const std::string& text) {
  throw std::logic_error("messages.proto: bad default '" + text + "' for " + f.full_name());
}

double parse_double(const FD& f, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') bad_default(f, text);
  return v;
}

std::uint64_t parse_unsigned(const FD& f, const std::string& text) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) bad_default(f, text);
  return v;
}

const pb::EnumValueDescriptor* enum_value_named(const pb::EnumDescriptor& e, const std::string& name) {
  for (int i = 0; i < e.value_count(); ++i)
    if (lower(e.value(i)->name()) == lower(name)) return e.value(i);
  return nullptr;
}

void set_scalar(pb::Message& m, const FD& f, const std::string& text) {
  const pb::Reflection& r = *m.GetReflection();
  switch (f.cpp_type()) {
    case FD::CPPTYPE_DOUBLE: r.SetDouble(&m, &f, parse_double(f, text)); break;
    case FD::CPPTYPE_UINT32: r.SetUInt32(&m, &f, static_cast<std::uint32_t>(parse_unsigned(f, text))); break;
    case FD::CPPTYPE_UINT64: r.SetUInt64(&m, &f, parse_unsigned(f, text)); break;
    case FD::CPPTYPE_BOOL:
      if (text != "true" && text != "false") bad_default(f, text);
      r.SetBool(&m, &f, text == "true");
      break;
    case FD::CPPTYPE_STRING: r.SetString(&m, &f, text); break;
    case FD::CPPTYPE_ENUM: {
      const auto* v = enum_value_named(*f.enum_type(), text);
      if (v == nullptr) bad_default(f, text);
      r.SetEnum(&m, &f, v);
      break;
    }
    default: bad_default(f, text);
  }
}

// A message-typed field's default_value holds "field=value" overrides of its own fields' defaults
// (the matrix and the vessel are both NeoHookean, with different moduli).
void apply_overrides(pb::Message& m, const FD& parent, const std::string& text) {
  for (const auto& item : words(text)) {
    const auto eq = item.find('=');
    const FD* f = eq == std::string::npos ? nullptr : m.GetDescriptor()->FindFieldByName(item.substr(0, eq));
    if (f == nullptr || f->is_repeated() || f->cpp_type() == FD::CPPTYPE_MESSAGE) bad_default(parent, text);
    set_scalar(m, *f, item.substr(eq + 1));
  }
}

void fill_field(pb::Message& m, const FD& f) {
  const v1::ParameterSpec& spec = parameter_spec(f);
  const pb::Reflection& r = *m.GetReflection();
  if (f.cpp_type() == FD::CPPTYPE_MESSAGE && !f.is_repeated()) {
    pb::Message& child = *r.MutableMessage(&m, &f);
    fill_defaults(child);
    if (spec.has_default_value()) apply_overrides(child, f, spec.default_value());
    return;
  }
  if (!spec.has_default_value()) return;
  if (f.is_repeated()) {
    if (f.cpp_type() != FD::CPPTYPE_DOUBLE) bad_default(f, spec.default_value());
    r.ClearField(&m, &f);
    for (const auto& w : words(spec.default_value())) r.AddDouble(&m, &f, parse_double(f, w));
    return;
  }
  set_scalar(m, f, spec.default_value());
}

bool in_range(const v1::ParameterSpec& s, double v) {
  if (s.has_min() && (s.min_exclusive() ? !(v > s.min()) : !(v >= s.min()))) return false;
  if (s.has_max() && (s.max_exclusive() ? !(v < s.max()) : !(v <= s.max()))) return false;
  return true;
}

std::string join_path(const std::string& path, const std::string& name) {
  return path.empty() ? name : path + "." + name;
}

class Validator {
 public:
  explicit Validator(std::vector<ParameterProblem>& problems) : problems_(problems) {}

  void message(const pb::Message& m, const std::string& path) {
    const pb::Descriptor& d = *m.GetDescriptor();
    for (int i = 0; i < d.field_count(); ++i) field(m, *d.field(i), join_path(path, d.field(i)->name()));
    apply_parameter_rules(m, path, problems_);
  }

 private:
  void field(const pb::Message& m, const FD& f, const std::string& path) {
    const pb::Reflection& r = *m.GetReflection();
    const v1::ParameterSpec& spec = parameter_spec(f);
    if (f.is_repeated()) return repeated(m, f, spec, path);
    switch (f.cpp_type()) {
      case FD::CPPTYPE_DOUBLE: number(spec, r.GetDouble(m, &f), path); break;
      case FD::CPPTYPE_UINT32: number(spec, r.GetUInt32(m, &f), path); break;
      case FD::CPPTYPE_UINT64: number(spec, static_cast<double>(r.GetUInt64(m, &f)), path); break;
      case FD::CPPTYPE_ENUM:
        if (f.enum_type()->FindValueByNumber(r.GetEnumValue(m, &f)) == nullptr)
          add(path, "unknown value " + std::to_string(r.GetEnumValue(m, &f)));
        break;
      case FD::CPPTYPE_MESSAGE: message(r.GetMessage(m, &f), path); break;
      default: break;
    }
  }

  void repeated(const pb::Message& m, const FD& f, const v1::ParameterSpec& spec, const std::string& path) {
    const pb::Reflection& r = *m.GetReflection();
    const int n = r.FieldSize(m, &f);
    if (spec.has_length() && n != static_cast<int>(spec.length())) {
      add(path, "needs " + std::to_string(spec.length()) + " values (got " + std::to_string(n) + ")");
      return;
    }
    if (f.cpp_type() != FD::CPPTYPE_DOUBLE) return;
    for (int k = 0; k < n; ++k) number(spec, r.GetRepeatedDouble(m, &f, k), path + "[" + std::to_string(k) + "]");
  }

  void number(const v1::ParameterSpec& spec, double v, const std::string& path) {
    if (!std::isfinite(v)) add(path, "must be finite");
    else if (!in_range(spec, v)) add(path, describe_range(spec) + " (got " + format_number(v) + ")");
  }

  void add(const std::string& path, const std::string& reason) { problems_.push_back({path, reason}); }

  std::vector<ParameterProblem>& problems_;
};

std::string type_name(const FD& f, const v1::ParameterSpec& spec) {
  if (f.is_repeated()) {
    return "list of " + (spec.has_length() ? std::to_string(spec.length()) + " " : std::string()) + "numbers";
  }
  switch (f.cpp_type()) {
    case FD::CPPTYPE_DOUBLE: return "number";
    case FD::CPPTYPE_UINT32:
    case FD::CPPTYPE_UINT64: return "integer";
    case FD::CPPTYPE_BOOL: return "true/false";
    case FD::CPPTYPE_STRING: return "text";
    case FD::CPPTYPE_ENUM: {
      std::string names;
      for (int i = 0; i < f.enum_type()->value_count(); ++i) {
        const std::string n = lower(f.enum_type()->value(i)->name());
        if (n.find("unspecified") == std::string::npos) names += (names.empty() ? "" : " | ") + n;
      }
      return names;
    }
    default: return "";
  }
}

void list_into(const pb::Descriptor& type, const std::string& path, v1::ParameterOwner owner,
               const std::map<std::string, std::string>& overrides, std::vector<ParameterEntry>& out) {
  for (int i = 0; i < type.field_count(); ++i) {
    const FD& f = *type.field(i);
    const v1::ParameterSpec& spec = parameter_spec(f);
    if (spec.hidden()) continue;
    const v1::ParameterOwner own = spec.owner() != v1::PARAMETER_OWNER_UNSPECIFIED ? spec.owner() : owner;
    const std::string p = join_path(path, f.name());
    if (f.cpp_type() == FD::CPPTYPE_MESSAGE && f.is_repeated()) continue;  // listed as their own section
    if (f.cpp_type() == FD::CPPTYPE_MESSAGE) {
      std::map<std::string, std::string> sub;
      for (const auto& item : words(spec.default_value())) {
        const auto eq = item.find('=');
        sub[item.substr(0, eq)] = item.substr(eq + 1);
      }
      list_into(*f.message_type(), p, own, sub, out);
      continue;
    }
    const auto o = overrides.find(f.name());
    ParameterEntry e{p, type_name(f, spec), o != overrides.end() ? o->second : spec.default_value(),
                     describe_range(spec), spec.unit(), spec.symbol(), spec.equation(), spec.help(), own, &f};
    out.push_back(std::move(e));
  }
}

}  // namespace

const v1::ParameterSpec& parameter_spec(const pb::FieldDescriptor& field) {
  return field.options().GetExtension(v1::parameter);
}

void fill_defaults(pb::Message& message) {
  const pb::Descriptor& d = *message.GetDescriptor();
  for (int i = 0; i < d.field_count(); ++i) fill_field(message, *d.field(i));
}

std::vector<ParameterProblem> validate_parameters(const pb::Message& message, const std::string& path) {
  std::vector<ParameterProblem> problems;
  Validator(problems).message(message, path);
  return problems;
}

void require_valid_parameters(const pb::Message& message, const std::string& path) {
  const auto problems = validate_parameters(message, path);
  if (problems.empty()) return;
  std::string reason;
  for (const auto& p : problems) reason += (reason.empty() ? "" : "; ") + p.text();
  throw ProtocolError(v1::INVALID_ARGUMENT, reason);
}

std::vector<ParameterProblem> set_parameter_from_text(pb::Message& m, const FD& f, const std::string& text,
                                                      const std::string& path) {
  try {
    set_scalar(m, f, text);
  } catch (const std::logic_error&) {
    const std::string expected = f.cpp_type() == FD::CPPTYPE_ENUM ? "one of: " + type_name(f, parameter_spec(f))
                                 : f.cpp_type() == FD::CPPTYPE_BOOL ? "true or false"
                                 : f.cpp_type() == FD::CPPTYPE_DOUBLE ? "a number"
                                                                      : "a non-negative integer";
    return {{path, "must be " + expected + " (got '" + text + "')"}};
  }
  return {};
}

std::string parameter_text(const pb::Message& m, const FD& f) {
  const pb::Reflection& r = *m.GetReflection();
  switch (f.cpp_type()) {
    case FD::CPPTYPE_DOUBLE: return format_number(r.GetDouble(m, &f));
    case FD::CPPTYPE_UINT32: return std::to_string(r.GetUInt32(m, &f));
    case FD::CPPTYPE_UINT64: return std::to_string(r.GetUInt64(m, &f));
    case FD::CPPTYPE_BOOL: return r.GetBool(m, &f) ? "true" : "false";
    case FD::CPPTYPE_STRING: return r.GetString(m, &f);
    case FD::CPPTYPE_ENUM: return lower(r.GetEnum(m, &f)->name());
    default: return "";
  }
}

std::string format_number(double v) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string describe_range(const v1::ParameterSpec& s) {
  if (!s.has_min() && !s.has_max()) return "";
  if (!s.has_max()) return std::string("must be ") + (s.min_exclusive() ? "> " : ">= ") + format_number(s.min());
  if (!s.has_min()) return std::string("must be ") + (s.max_exclusive() ? "< " : "<= ") + format_number(s.max());
  return std::string("must be in ") + (s.min_exclusive() ? "(" : "[") + format_number(s.min()) + ", " +
         format_number(s.max()) + (s.max_exclusive() ? ")" : "]");
}

std::vector<ParameterEntry> list_parameters(const pb::Descriptor& type, const std::string& path) {
  std::vector<ParameterEntry> out;
  list_into(type, path, v1::MODEL, {}, out);
  return out;
}

}  // namespace angio::protocol
