#include "model/density_scale.hpp"

#include <algorithm>
#include <cmath>

namespace angio::model {

double density_factor(double rho, const DensityScaleParameters& p) {
  return std::max(0.0, p.c0 + p.c1 * std::exp(-p.c2 * rho));
}

double density_scale(double rho, const DensityScaleParameters& p) {
  if (p.released_code) return rho == p.reference_density ? 1.0 : density_factor(rho, p);
  return density_factor(rho, p) / density_factor(p.reference_density, p);
}

double density_scale_derivative(double rho, const DensityScaleParameters& p) {
  if (p.c0 + p.c1 * std::exp(-p.c2 * rho) <= 0) return 0;
  const double df = -p.c2 * p.c1 * std::exp(-p.c2 * rho);
  if (p.released_code) return rho == p.reference_density ? 0.0 : df;
  return df / density_factor(p.reference_density, p);
}

}  // namespace angio::model
