#pragma once
// Compressible neo-Hookean solid (Eqs. 14 and 16 for ν = 0):
//   W = μ/2 (I1 − 3) − μ ln J + λ/2 (ln J)²,  S = μ (I − C⁻¹) + λ ln J C⁻¹,
// so σ = μ/J (B − I) + λ ln J / J · I, and with ν = 0 (λ = 0, μ = E/2) exactly σ = E/(2J)(B − I).
#include <stdexcept>

#include "mechanics_service/materials/voigt.hpp"

namespace angio::mechanics {

struct NeoHookeanParameters {
  double youngs_modulus = 0;  // E, MPa
  double poisson_ratio = 0;   // ν ∈ [0, 0.5)
  bool operator==(const NeoHookeanParameters&) const = default;
};

class NeoHookean {
 public:
  // Throws std::invalid_argument for E ≤ 0 or ν outside [0, 0.5).
  explicit NeoHookean(const NeoHookeanParameters& p);
  // C = FᵀF (right Cauchy–Green). Requires det C > 0.
  MaterialPoint response(const Mat3& right_cauchy_green, bool with_tangent) const;
  double shear_modulus() const { return mu_; }
  double lame_lambda() const { return lambda_; }

 private:
  double mu_ = 0, lambda_ = 0;
};

}  // namespace angio::mechanics
