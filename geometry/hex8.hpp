#pragma once
// Trilinear hexahedron (hex8) in VTK_HEXAHEDRON node order: corners 0-3 on ζ = -1 counter-
// clockwise seen from +ζ, 4-7 above them. Pure functions of natural coordinates ξ ∈ [-1, 1]³.
#include <Eigen/Dense>
#include <array>
#include <vector>

namespace angio::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Hex8Shape = Eigen::Matrix<double, 8, 1>;     // N_a(ξ)
using Hex8Gradient = Eigen::Matrix<double, 8, 3>;  // ∂N_a/∂ξ_i
using Hex8Coordinates = Eigen::Matrix<double, 8, 3>;  // corner positions, one row per node

// Natural coordinates of the eight corners.
inline constexpr std::array<std::array<int, 3>, 8> kHex8Corners{{
    {-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
    {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}}};

Hex8Shape hex8_shape(const Vec3& xi);
Hex8Gradient hex8_gradient(const Vec3& xi);

// x(ξ) = Σ N_a(ξ) x_a
Vec3 hex8_map(const Hex8Coordinates& x, const Vec3& xi);
// J_ij = ∂x_i/∂ξ_j
Mat3 hex8_jacobian(const Hex8Coordinates& x, const Vec3& xi);

struct QuadraturePoint {
  Vec3 xi;
  double weight;
};
// Tensor-product Gauss–Legendre rule with n = 1, 2 or 3 points per direction.
std::vector<QuadraturePoint> hex_gauss_rule(int points_per_direction);

// Volume of the element by 2×2×2 Gauss (exact for a trilinear map).
double hex8_volume(const Hex8Coordinates& x);

}  // namespace angio::geometry
