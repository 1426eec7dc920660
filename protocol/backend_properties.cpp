#include "protocol/backend_properties.hpp"

#include <google/protobuf/descriptor.h>

#include <algorithm>
#include <set>

#include "google/protobuf/empty.pb.h"

namespace angio::protocol {

std::unique_ptr<pb::Message> builtin_backend_properties(const std::string& backend) {
  if (backend.empty() || backend == "finite_strain" || backend == "small_strain")
    return std::make_unique<v1::FiniteStrainProperties>(with_defaults<v1::FiniteStrainProperties>());
  if (backend == "none") return std::make_unique<google::protobuf::Empty>();
  return nullptr;
}

std::vector<v1::BackendProperty> properties_of(const pb::Message& declared) {
  std::vector<v1::BackendProperty> out;
  const pb::Descriptor& d = *declared.GetDescriptor();
  for (int i = 0; i < d.field_count(); ++i) {
    v1::BackendProperty p;
    p.set_name(d.field(i)->name());
    p.set_value(parameter_text(declared, *d.field(i)));
    out.push_back(std::move(p));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name() < b.name(); });
  return out;
}

std::vector<ParameterProblem> read_backend_properties(
    const google::protobuf::RepeatedPtrField<v1::BackendProperty>& properties, pb::Message& declared,
    const std::string& path) {
  std::vector<ParameterProblem> problems;
  const pb::Descriptor& d = *declared.GetDescriptor();
  std::set<std::string> seen;
  for (const auto& p : properties) {
    const std::string at = path + "." + p.name();
    const pb::FieldDescriptor* f = d.FindFieldByName(p.name());
    if (f == nullptr) {
      std::string names;
      for (int i = 0; i < d.field_count(); ++i) names += (i ? ", " : "") + d.field(i)->name();
      problems.push_back({at, "not a property of this backend (it has: " + (names.empty() ? "none" : names) + ")"});
    } else if (!seen.insert(p.name()).second) {
      problems.push_back({at, "given twice"});
    } else {
      for (auto& q : set_parameter_from_text(declared, *f, p.value(), at)) problems.push_back(std::move(q));
    }
  }
  if (problems.empty()) problems = validate_parameters(declared, path);
  return problems;
}

}  // namespace angio::protocol
