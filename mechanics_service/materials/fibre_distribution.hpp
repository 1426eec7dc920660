#pragma once
// Continuous fibre distribution, uniform over the unit sphere, tension only (Eqs. 17-18):
//   S_fib = 2 ∫ β ξ (I_n − 1)^(β−1) H(I_n − 1) N⊗N dA,  I_n = N·C·N,
// so σ_fib = (2/J) ∫ … (FN)⊗(FN) dA as model.md §5 writes it. The integral is over the whole
// unit sphere (area 4π, no normalisation), approximated by a UnitSphereRule.
//   C_fib = 4 ∫ β (β−1) ξ (I_n − 1)^(β−2) H(I_n − 1) N⊗N⊗N⊗N dA.
// β ≥ 2 keeps the tangent bounded at I_n = 1 (β = 2.5: C¹ stress, continuous tangent).
#include <cstddef>

#include "mechanics_service/materials/unit_sphere_rule.hpp"
#include "mechanics_service/materials/voigt.hpp"

namespace angio::mechanics {

struct FibreParameters {
  double modulus = 0;               // ξ, MPa
  double exponent = 2.5;            // β
  std::size_t quadrature_points = 320;
  bool operator==(const FibreParameters&) const = default;
};

class FibreDistribution {
 public:
  // Throws std::invalid_argument for ξ < 0, β < 2 or an unsupported rule size.
  explicit FibreDistribution(const FibreParameters& p);
  MaterialPoint response(const Mat3& right_cauchy_green, bool with_tangent) const;
  const UnitSphereRule& rule() const { return rule_; }

 private:
  double xi_, beta_;
  UnitSphereRule rule_;
  std::vector<Vec6> nn_;  // N⊗N in Voigt form, one per hemisphere direction
};

}  // namespace angio::mechanics
