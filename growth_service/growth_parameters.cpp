#include "growth_service/growth_parameters.hpp"

#include <cmath>
#include <stdexcept>

namespace angio::growth {

double GrowthCurve::operator()(double t) const {
  return offset + amplitude / (1 + std::exp(-(t - midpoint) / width));
}

namespace {
void require(bool ok, const char* field, const char* reason) {
  if (!ok) throw std::invalid_argument(std::string("growth.") + field + ": " + reason);
}
}  // namespace

void validate(const GrowthParameters& p) {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(p.initial_density) && p.initial_density > 0, "initial_density", "must be > 0");
  require(finite(p.seeding_density_per_ml) && p.seeding_density_per_ml >= 0, "seeding_density_per_ml",
          "must be >= 0");
  require(p.fragment_count > 0 || p.seeding_density_per_ml > 0, "fragment_count",
          "0 needs a positive seeding_density_per_ml");
  require(finite(p.fragment_length) && p.fragment_length > 0, "fragment_length", "must be > 0");
  require(finite(p.growth_curve.width) && p.growth_curve.width > 0, "growth_curve.width", "must be > 0");
  require(finite(p.growth_curve.amplitude) && finite(p.growth_curve.midpoint) && finite(p.growth_curve.offset),
          "growth_curve", "must be finite");
  require(finite(p.length_scale) && p.length_scale >= 0, "length_scale", "must be >= 0");
  require(finite(p.fibril_weight) && p.fibril_weight >= 0, "fibril_weight", "must be >= 0");
  require(finite(p.parent_weight) && p.parent_weight >= 0, "parent_weight", "must be >= 0");
  require(p.fibril_weight + p.parent_weight > 0, "parent_weight", "fibril_weight + parent_weight must be > 0");
  require(finite(p.branch_rate) && p.branch_rate >= 0, "branch_rate", "must be >= 0");
  require(finite(p.initial_branch_probability) && p.initial_branch_probability >= 0 &&
              p.initial_branch_probability <= 1,
          "initial_branch_probability", "must be in [0, 1]");
  require(finite(p.anastomosis_distance) && p.anastomosis_distance >= 0, "anastomosis_distance", "must be >= 0");
  require(finite(p.vessel_radius) && p.vessel_radius >= 0, "vessel_radius", "must be >= 0");
  require(finite(p.density_scale.reference_density) && p.density_scale.reference_density > 0,
          "density_scale.reference_density", "must be > 0");
  require(model::density_factor(p.density_scale.reference_density, p.density_scale) > 0, "density_scale",
          "f(reference_density) must be > 0");
  for (int d = 0; d < 3; ++d)
    require(finite(p.alignment_region[d]) && finite(p.alignment_region[d + 3]) &&
                p.alignment_region[d] < p.alignment_region[d + 3],
            "alignment_region", "needs xmin ymin zmin xmax ymax zmax with min < max");
  require(finite(p.alignment_bin_width_deg) && p.alignment_bin_width_deg > 0 && p.alignment_bin_width_deg <= 90,
          "alignment_bin_width_deg", "must be in (0, 90]");
}

}  // namespace angio::growth
