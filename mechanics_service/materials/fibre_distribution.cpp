#include "mechanics_service/materials/fibre_distribution.hpp"

#include <cmath>
#include <stdexcept>

namespace angio::mechanics {

FibreDistribution::FibreDistribution(const FibreParameters& p)
    : xi_(p.modulus), beta_(p.exponent), rule_(UnitSphereRule::with_size(p.quadrature_points)) {
  if (!(p.modulus >= 0) || !std::isfinite(p.modulus))
    throw std::invalid_argument("fibre distribution: modulus ξ must be >= 0");
  if (!(p.exponent >= 2) || !std::isfinite(p.exponent))
    throw std::invalid_argument("fibre distribution: exponent β must be >= 2");
  for (const auto& n : rule_.hemisphere_directions())
    nn_.push_back((Vec6() << n.x() * n.x(), n.y() * n.y(), n.z() * n.z(), n.x() * n.y(),
                   n.y() * n.z(), n.x() * n.z()).finished());
}

MaterialPoint FibreDistribution::response(const Mat3& c, bool with_tangent) const {
  MaterialPoint out;
  if (xi_ == 0) return out;
  const auto& w = rule_.hemisphere_weights();
  // I_n = N·C·N = nn · (C11, C22, C33, 2C12, 2C23, 2C13).
  const Vec6 cv = (Vec6() << c(0, 0), c(1, 1), c(2, 2), 2 * c(0, 1), 2 * c(1, 2), 2 * c(0, 2)).finished();
  for (std::size_t q = 0; q < nn_.size(); ++q) {
    const double stretch = nn_[q].dot(cv) - 1;  // I_n − 1
    if (!(stretch > 0)) continue;               // H(I_n − 1): fibres carry no compression
    // β = 2.5 (the model's value) by sqrt: pow was a third of this loop's time (perf), and
    // sqrt is correctly rounded, so it is the same (I_n − 1)^(1/2) to within pow's own error.
    const double p2 = beta_ == 2.5 ? std::sqrt(stretch) : std::pow(stretch, beta_ - 2);
    out.stress += (2 * w[q] * beta_ * xi_ * p2 * stretch) * nn_[q];
    if (with_tangent)
      out.tangent.noalias() += (4 * w[q] * beta_ * (beta_ - 1) * xi_ * p2) * (nn_[q] * nn_[q].transpose());
  }
  out.scale = out.stress.cwiseAbs();  // a sum of tension-only terms of one sign per direction
  return out;
}

}  // namespace angio::mechanics
