#pragma once
// Passive (elastic) part of the gel, the mixture of Eq. (13):
//   σ_P = φ σ_V + (1 − φ) σ_ECM,  σ_ECM = σ_M + σ_fib   (Eqs. 14-18)
// All parts share F, so the same weights hold for S and its tangent. φ is the vessel volume
// fraction of the element (from the growth service), in [0, 1].
#include <optional>

#include "mechanics_service/materials/fibre_distribution.hpp"
#include "mechanics_service/materials/neo_hookean.hpp"

namespace angio::mechanics {

struct PassiveMixtureParameters {
  NeoHookeanParameters matrix{3.452e-5, 0.0};  // ground matrix σ_M, E_M
  NeoHookeanParameters vessel{3.452e-3, 0.0};  // vessels σ_V, E_vess
  FibreParameters fibres{3.452e-4, 2.5, 320};  // ξ = 0 switches the fibres off
  bool operator==(const PassiveMixtureParameters&) const = default;
};

class PassiveMixture {
 public:
  explicit PassiveMixture(const PassiveMixtureParameters& p);
  // Throws std::invalid_argument for φ outside [0, 1].
  MaterialPoint response(const Mat3& right_cauchy_green, double phi, bool with_tangent) const;

 private:
  NeoHookean matrix_, vessel_;
  std::optional<FibreDistribution> fibres_;
};

}  // namespace angio::mechanics
