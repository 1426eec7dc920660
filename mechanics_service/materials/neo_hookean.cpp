#include "mechanics_service/materials/neo_hookean.hpp"

#include <cmath>

namespace angio::mechanics {

NeoHookean::NeoHookean(const NeoHookeanParameters& p) {
  if (!(p.youngs_modulus > 0) || !std::isfinite(p.youngs_modulus))
    throw std::invalid_argument("neo-Hookean: Young's modulus must be > 0");
  if (!(p.poisson_ratio >= 0 && p.poisson_ratio < 0.5))
    throw std::invalid_argument("neo-Hookean: Poisson ratio must be in [0, 0.5)");
  mu_ = p.youngs_modulus / (2 * (1 + p.poisson_ratio));
  lambda_ = p.youngs_modulus * p.poisson_ratio / ((1 + p.poisson_ratio) * (1 - 2 * p.poisson_ratio));
}

MaterialPoint NeoHookean::response(const Mat3& c, bool with_tangent) const {
  MaterialPoint out;
  const double det_c = c.determinant();
  const Mat3 c_inv = c.inverse();
  // λ = 0 branch kept exact: ln J is never formed, so ν = 0 gives E/(2J)(B − I) to the last bit.
  const double lnj = lambda_ != 0 ? 0.5 * std::log(det_c) : 0.0;
  out.stress = to_voigt(mu_ * (Mat3::Identity() - c_inv) + (lambda_ * lnj) * c_inv);
  out.scale = to_voigt(mu_ * (Mat3::Identity() + c_inv.cwiseAbs()) + std::abs(lambda_ * lnj) * c_inv.cwiseAbs());
  if (with_tangent) {
    const Vec6 ci = to_voigt(c_inv);
    out.tangent = lambda_ * ci * ci.transpose() + 2 * (mu_ - lambda_ * lnj) * symmetric_product(c_inv);
  }
  return out;
}

}  // namespace angio::mechanics
