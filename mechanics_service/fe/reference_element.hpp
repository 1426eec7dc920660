#pragma once
// Reference-configuration data of a hex8 element for the total Lagrangian formulation: at each of
// the 2×2×2 Gauss points the shape values N, the material gradients G = ∂N/∂X and the weight
// w·det(∂X/∂ξ); at each corner the gradients used for the nodal deformation gradient.
// Computed once at initialisation (the reference configuration never changes).
#include <array>
#include <vector>

#include "geometry/hex_mesh.hpp"

namespace angio::mechanics {

inline constexpr int kGaussPoints = 8;

struct ReferenceElement {
  std::array<geometry::Hex8Shape, kGaussPoints> shape;
  std::array<geometry::Hex8Gradient, kGaussPoints> gradient;  // ∂N_a/∂X_J at the Gauss points
  std::array<double, kGaussPoints> weight;                    // w_q det(∂X/∂ξ)
  std::array<geometry::Hex8Gradient, 8> corner_gradient;      // ∂N_a/∂X_J at the corners
  geometry::Hex8Gradient centre_gradient;                     // at ξ = 0
};

// Throws std::invalid_argument naming the element when det(∂X/∂ξ) ≤ 0 at a Gauss point or corner.
std::vector<ReferenceElement> make_reference_elements(const geometry::HexMesh& mesh);

// F = I + Σ_a u_a ⊗ G_a for the element displacement u (8×3, one row per node).
inline Eigen::Matrix3d deformation_gradient(const geometry::Hex8Coordinates& u,
                                            const geometry::Hex8Gradient& g) {
  return Eigen::Matrix3d::Identity() + u.transpose() * g;
}

}  // namespace angio::mechanics
