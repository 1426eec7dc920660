#pragma once
// Symmetric second-order tensors and their fourth-order tangents in Voigt form, the currency of
// the material classes. Order (11, 22, 33, 12, 23, 13). A stress vector holds the tensor
// components; a strain increment holds engineering shears (2E12, ...), so that dS = C dE with C
// the 6×6 matrix of C_IJKL (minor symmetries folded in).
#include <Eigen/Dense>

namespace angio::mechanics {

using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline constexpr int kVoigtI[6] = {0, 1, 2, 0, 1, 0};
inline constexpr int kVoigtJ[6] = {0, 1, 2, 1, 2, 2};

inline Vec6 to_voigt(const Mat3& s) {
  Vec6 v;
  for (int a = 0; a < 6; ++a) v(a) = s(kVoigtI[a], kVoigtJ[a]);
  return v;
}

inline Mat3 from_voigt(const Vec6& v) {
  Mat3 s;
  for (int a = 0; a < 6; ++a) s(kVoigtI[a], kVoigtJ[a]) = s(kVoigtJ[a], kVoigtI[a]) = v(a);
  return s;
}

// Second Piola–Kirchhoff stress S and its tangent C = ∂S/∂E at one point.
struct MaterialPoint {
  Vec6 stress = Vec6::Zero();
  Mat6 tangent = Mat6::Zero();
  // Σ |terms| of `stress` before they cancel, per component: the size its rounding error scales
  // with (μ(I − C⁻¹) is a small difference of O(μ) terms at small strain). The Newton solver's
  // roundoff floor is measured against it (docs/mechanics.md, "Convergence").
  Vec6 scale = Vec6::Zero();
};

// Voigt matrix of the fourth-order tensor A_IJKL = ½(a_IK a_JL + a_IL a_JK) for symmetric a
// (the "a ⊙ a" product that appears in every hyperelastic tangent).
inline Mat6 symmetric_product(const Mat3& a) {
  Mat6 c;
  for (int p = 0; p < 6; ++p)
    for (int q = 0; q < 6; ++q) {
      const int i = kVoigtI[p], j = kVoigtJ[p], k = kVoigtI[q], l = kVoigtJ[q];
      c(p, q) = 0.5 * (a(i, k) * a(j, l) + a(i, l) * a(j, k));
    }
  return c;
}

}  // namespace angio::mechanics
