#pragma once
// Where the assembly gets σ_A and ∂σ_A/∂x at the integration points: one batch call per residual
// with all current Gauss-point positions. The production source is the SproutStressField
// (sprout_field_source.hpp); tests can put an independent direct sum behind the same interface.
// Values exclude S(t) and s_ρ, which the assembly applies per integration point.
#include <functional>
#include <memory>
#include <vector>

#include "mechanics_service/active_stress/sprout_stress_field.hpp"

namespace angio::mechanics {

class ActiveStressSource {
 public:
  virtual ~ActiveStressSource() = default;
  // out[i] for points[i]; deterministic whatever the thread count.
  virtual void evaluate(const std::vector<Vec3>& points, bool with_gradient,
                        std::vector<StressSample>& out) const = 0;
  // The same sum restricted to the sources within `radius` of each point, with a C¹ taper over
  // the outer `taper` share of the radius: the near part σ_near of the split
  // σ_A = σ_near + σ_rest that lets LinearisedActiveStress linearise only the smooth remainder
  // (docs/mechanics.md, "Split active stress"). Null when a source cannot split; the whole field
  // is then linearised.
  virtual std::unique_ptr<ActiveStressSource> near_part(double /*radius*/, double /*taper*/) const {
    return nullptr;
  }
};

// Builds the source for one solve's sprouts (positions fixed during the solve).
using ActiveStressFactory = std::function<std::unique_ptr<ActiveStressSource>(
    const std::vector<Sprout>&, const SproutStressParameters&)>;

}  // namespace angio::mechanics
