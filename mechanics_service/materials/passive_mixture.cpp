#include "mechanics_service/materials/passive_mixture.hpp"

#include <stdexcept>

namespace angio::mechanics {

PassiveMixture::PassiveMixture(const PassiveMixtureParameters& p) : matrix_(p.matrix), vessel_(p.vessel) {
  if (p.fibres.modulus != 0) fibres_.emplace(p.fibres);
}

MaterialPoint PassiveMixture::response(const Mat3& c, double phi, bool with_tangent) const {
  if (!(phi >= 0 && phi <= 1)) throw std::invalid_argument("mixture: vessel fraction φ must be in [0, 1]");
  MaterialPoint ecm = matrix_.response(c, with_tangent);
  if (fibres_) {
    const MaterialPoint f = fibres_->response(c, with_tangent);
    ecm.stress += f.stress;
    ecm.tangent += f.tangent;
    ecm.scale += f.scale;
  }
  if (phi == 0) return ecm;
  const MaterialPoint v = vessel_.response(c, with_tangent);
  MaterialPoint out;
  out.stress = phi * v.stress + (1 - phi) * ecm.stress;  // Eq. (13)
  out.scale = phi * v.scale + (1 - phi) * ecm.scale;
  if (with_tangent) out.tangent = phi * v.tangent + (1 - phi) * ecm.tangent;
  return out;
}

}  // namespace angio::mechanics
