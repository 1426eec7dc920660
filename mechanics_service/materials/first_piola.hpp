#pragma once
// The stresses as the total Lagrangian element needs them: first Piola–Kirchhoff P and its
// derivatives, with 9-vectors indexed (iJ) → 3i + J (F row-major).
//   passive:  P = F S,            ∂P_iJ/∂F_kL = δ_ik S_JL + F_iI C_IJKL F_kK
//   active:   P = J σ_A F⁻ᵀ (Eq. 12 pulled back), with σ_A(x) depending on the current position,
//             ∂P_iJ/∂F_kL = P_iJ F⁻¹_Lk − P_iL F⁻¹_Jk,   ∂P_iJ/∂x_k = J (∂σ_A/∂x_k F⁻ᵀ)_iJ
// The active tangent is not symmetric (σ_A is a follower-type internal load without a potential).
#include <array>

#include "mechanics_service/materials/voigt.hpp"

namespace angio::mechanics {

using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat93 = Eigen::Matrix<double, 9, 3>;

struct FirstPiolaPoint {
  Mat3 stress = Mat3::Zero();                    // P
  Mat9 tangent = Mat9::Zero();                   // ∂P/∂F
  Mat93 position_tangent = Mat93::Zero();        // ∂P/∂x (active stress only)
};

// Adds the passive part from S and C = ∂S/∂E to `out`.
void add_passive_first_piola(const Mat3& f, const MaterialPoint& s, bool with_tangent, FirstPiolaPoint& out);

// Adds the active part for the Cauchy stress σ_A (already scaled by S(t) s_ρ) and its spatial
// gradient (gradient[k] = ∂σ_A/∂x_k, same scaling). Requires det F > 0.
void add_active_first_piola(const Mat3& f, const Mat3& sigma, const std::array<Mat3, 3>& gradient,
                            bool with_tangent, FirstPiolaPoint& out);

}  // namespace angio::mechanics
