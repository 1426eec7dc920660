#pragma once
// For the "every parameter is consumed by its owner" tests: every leaf field of a config message,
// each changed on its own to another valid value. A mapping that ignores a field maps the changed
// config to the same parameters as the default one, and the test names the field.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "protocol/parameters.hpp"

namespace angio::test {

namespace pb = google::protobuf;

struct Perturbation {
  std::string path;  // the changed field, e.g. "mechanics.fibres.exponent" or "...ramp[2]"
  std::unique_ptr<pb::Message> config;
};

namespace detail {

// Other values to try for a number that is now `v` (never `v` itself).
inline std::vector<double> candidates(double v) {
  std::vector<double> out;
  for (double c : {v * 1.25 + 0.125, v * 0.75 - 0.125, v + 1, v - 1, v * 0.5, v / 3 + 1e-3, 1e-3, 0.5, 2.0})
    if (c != v) out.push_back(c);
  return out;
}

// Tries values until the whole config is still valid (ranges and rules): a perturbation that the
// service would reject tests nothing.
inline bool try_values(pb::Message& root, const std::string& root_path, const std::vector<double>& values,
                       const std::function<void(double)>& set) {
  for (double v : values) {
    set(v);
    if (protocol::validate_parameters(root, root_path).empty()) return true;
  }
  return false;
}

// The message at `trail` (field indices from the root) inside `m`.
inline pb::Message& at(pb::Message& m, const std::vector<int>& trail) {
  pb::Message* cur = &m;
  for (int i : trail) cur = cur->GetReflection()->MutableMessage(cur, cur->GetDescriptor()->field(i));
  return *cur;
}

inline void perturb_field(const pb::Message& root, const std::string& root_path, const std::vector<int>& trail,
                          const pb::FieldDescriptor& f, const std::string& path, std::vector<Perturbation>& out) {
  using FD = pb::FieldDescriptor;
  auto make = [&](const std::string& p, const std::function<bool(pb::Message&, pb::Message&)>& change) {
    std::unique_ptr<pb::Message> copy(root.New());
    copy->CopyFrom(root);
    pb::Message& owner = at(*copy, trail);
    if (change(*copy, owner)) out.push_back({p, std::move(copy)});
    else out.push_back({p + " (no valid other value)", nullptr});
  };
  if (f.is_repeated()) {
    std::unique_ptr<pb::Message> probe(root.New());
    probe->CopyFrom(root);
    const int size = at(*probe, trail).GetReflection()->FieldSize(at(*probe, trail), &f);
    for (int k = 0; k < size; ++k) {
      make(path + "[" + std::to_string(k) + "]", [&](pb::Message& all, pb::Message& m) {
        const double v = m.GetReflection()->GetRepeatedDouble(m, &f, k);
        return try_values(all, root_path, candidates(v), [&](double x) { m.GetReflection()->SetRepeatedDouble(&m, &f, k, x); });
      });
    }
    return;
  }
  make(path, [&](pb::Message& all, pb::Message& m) {
    const pb::Reflection& r = *m.GetReflection();
    switch (f.cpp_type()) {
      case FD::CPPTYPE_DOUBLE:
        return try_values(all, root_path, candidates(r.GetDouble(m, &f)), [&](double x) { r.SetDouble(&m, &f, x); });
      case FD::CPPTYPE_UINT32: {
        const double v = r.GetUInt32(m, &f);
        std::vector<double> c;
        for (double x : {v + 1, v * 2, v > 1 ? v - 1 : 2, 20.0, 80.0})  // 20, 80: unit-sphere rule sizes
          if (x != v) c.push_back(x);
        return try_values(all, root_path, c, [&](double x) { r.SetUInt32(&m, &f, static_cast<std::uint32_t>(x)); });
      }
      case FD::CPPTYPE_BOOL:
        r.SetBool(&m, &f, !r.GetBool(m, &f));
        return protocol::validate_parameters(all, root_path).empty();
      case FD::CPPTYPE_ENUM: {
        const int now = r.GetEnumValue(m, &f);
        for (int i = 0; i < f.enum_type()->value_count(); ++i) {
          const int v = f.enum_type()->value(i)->number();
          if (v == 0 || v == now) continue;
          r.SetEnumValue(&m, &f, v);
          if (protocol::validate_parameters(all, root_path).empty()) return true;
        }
        return false;
      }
      default: return false;
    }
  });
}

inline void leaves(const pb::Message& root, const std::string& root_path, std::vector<int>& trail,
                   const pb::Descriptor& type, const std::string& path, std::vector<Perturbation>& out) {
  for (int i = 0; i < type.field_count(); ++i) {
    const pb::FieldDescriptor& f = *type.field(i);
    const std::string p = path + "." + f.name();
    if (f.cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && f.is_repeated()) continue;  // e.g. properties
    if (f.cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      trail.push_back(i);
      leaves(root, root_path, trail, *f.message_type(), p, out);
      trail.pop_back();
    } else if (f.cpp_type() != pb::FieldDescriptor::CPPTYPE_STRING) {
      perturb_field(root, root_path, trail, f, p, out);
    }
  }
}

}  // namespace detail

// One perturbed copy of `config` per numeric, boolean and enum leaf field (strings are left to
// their own tests). `config` must be valid; `path` is its section name ("growth").
inline std::vector<Perturbation> perturb_each_parameter(const pb::Message& config, const std::string& path) {
  std::vector<Perturbation> out;
  std::vector<int> trail;
  detail::leaves(config, path, trail, *config.GetDescriptor(), path, out);
  return out;
}

// The owner recorded for a dotted path (inherited from the enclosing fields when not set).
inline ::angiocosim::v1::ParameterOwner owner_of(const pb::Descriptor& type, const std::string& dotted) {
  ::angiocosim::v1::ParameterOwner owner = ::angiocosim::v1::MODEL;
  const pb::Descriptor* d = &type;
  std::string rest = dotted.substr(dotted.find('.') + 1);
  if (const auto b = rest.find('['); b != std::string::npos) rest.resize(b);
  while (d != nullptr && !rest.empty()) {
    const auto dot = rest.find('.');
    const pb::FieldDescriptor* f = d->FindFieldByName(rest.substr(0, dot));
    if (f == nullptr) break;
    const auto o = protocol::parameter_spec(*f).owner();
    if (o != ::angiocosim::v1::PARAMETER_OWNER_UNSPECIFIED) owner = o;
    d = f->message_type();
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
  }
  return owner;
}

}  // namespace angio::test
