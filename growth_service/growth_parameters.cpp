#include "growth_service/growth_parameters.hpp"

#include <cmath>

namespace angio::growth {

double GrowthCurve::operator()(double t) const {
  return offset + amplitude / (1 + std::exp(-(t - midpoint) / width));
}

}  // namespace angio::growth
