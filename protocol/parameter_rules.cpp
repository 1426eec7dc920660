#include "protocol/parameter_rules.hpp"

#include "angiocosim/v1/messages.pb.h"
#include "model/density_scale.hpp"
#include "model/unit_sphere_sizes.hpp"

namespace angio::protocol {
namespace {

namespace v1 = ::angiocosim::v1;
using Problems = std::vector<ParameterProblem>;

std::string at(const std::string& path, const char* field) { return path.empty() ? field : path + "." + field; }

void growth_rules(const v1::GrowthConfig& g, const std::string& path, Problems& out) {
  if (!(g.fibril_weight() + g.parent_weight() > 0))
    out.push_back({at(path, "parent_weight"), "fibril_weight + parent_weight must be > 0"});
  const auto& box = g.alignment_region();
  if (box.size() != 6) return;
  for (int i = 0; i < 3; ++i) {
    if (!(box[i] < box[i + 3])) {
      out.push_back({at(path, "alignment_region"), "needs min < max on every axis (xmin ymin zmin xmax ymax zmax)"});
      return;
    }
  }
}

void density_scale_rules(const v1::DensityScale& d, const std::string& path, Problems& out) {
  model::DensityScaleParameters p{d.c0(), d.c1(), d.c2(), d.reference_density(), d.mode() == v1::RELEASED_CODE};
  if (!(model::density_factor(d.reference_density(), p) > 0))
    out.push_back({path, "f(reference_density) = c0 + c1·exp(−c2·ρ_ref) must be > 0"});
}

void fibre_rules(const v1::FibreDistribution& f, const std::string& path, Problems& out) {
  if (f.modulus() > 0 && !model::unit_sphere_rule_size_supported(f.quadrature_points()))
    out.push_back({at(path, "quadrature_points"), std::to_string(f.quadrature_points()) + " points: " +
                                                      model::kUnitSphereRuleSizes});
}

void viscoelastic_rules(const v1::Viscoelastic& v, const std::string& path, Problems& out) {
  if (v.enabled() && !(v.g0() + v.g1() > 0)) out.push_back({at(path, "g1"), "g0 + g1 must be > 0"});
}

void active_stress_rules(const v1::ActiveStress& a, const std::string& path, Problems& out) {
  if (a.ramp_size() == 4 && !(a.ramp(3) > 0))
    out.push_back({at(path, "ramp"), "the width r3 (4th value) must be > 0"});
}

}  // namespace

void apply_parameter_rules(const pb::Message& m, const std::string& path, Problems& out) {
  if (const auto* g = dynamic_cast<const v1::GrowthConfig*>(&m)) growth_rules(*g, path, out);
  else if (const auto* d = dynamic_cast<const v1::DensityScale*>(&m)) density_scale_rules(*d, path, out);
  else if (const auto* f = dynamic_cast<const v1::FibreDistribution*>(&m)) fibre_rules(*f, path, out);
  else if (const auto* v = dynamic_cast<const v1::Viscoelastic*>(&m)) viscoelastic_rules(*v, path, out);
  else if (const auto* a = dynamic_cast<const v1::ActiveStress*>(&m)) active_stress_rules(*a, path, out);
}

}  // namespace angio::protocol
