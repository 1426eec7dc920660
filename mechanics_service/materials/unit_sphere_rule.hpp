#pragma once
// Quadrature rules on the unit sphere for the fibre-distribution integral (Eq. 17). Two families:
//   icosahedral(k): 20k² points, the centroids of an icosahedron whose faces are split into k²
//     triangles, weighted by the exact spherical-triangle area (k = 4 gives the 320-point size the
//     reference implementation used);
//   mirrored_icosahedral(k): 40k² points, icosahedral(k) joined with its x <-> y mirror image at
//     half the weights. An icosahedron has the coordinate planes as mirror planes but not x = y,
//     so icosahedral(k) treats x and y slightly differently (by its quadrature error); the joined
//     rule has every symmetry of the cube (axis permutations and sign changes);
//   gauss_product(m): 2m² points, m-point Gauss–Legendre in cos θ times 2m equal steps in φ
//     (exact for polynomials of degree 2m − 1 in cos θ).
// Weights sum to 4π in both. Both are antipodally symmetric, so integrands that are even in N
// (every fibre term: N⊗N, N⊗N⊗N⊗N) are summed over one hemisphere with doubled weights.
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

namespace angio::mechanics {

class UnitSphereRule {
 public:
  static UnitSphereRule icosahedral(int subdivisions);
  static UnitSphereRule mirrored_icosahedral(int subdivisions);
  static UnitSphereRule gauss_product(int polar_points);
  // A rule of exactly `points` points: icosahedral if points = 20k², mirrored icosahedral if 40k²,
  // else product if 2m².
  // Throws std::invalid_argument otherwise (the message lists the nearest sizes).
  static UnitSphereRule with_size(std::size_t points);

  std::size_t size() const { return 2 * directions_.size(); }  // full-sphere point count
  // One hemisphere: each direction stands for itself and its antipode (weight doubled).
  const std::vector<Eigen::Vector3d>& hemisphere_directions() const { return directions_; }
  const std::vector<double>& hemisphere_weights() const { return weights_; }

 private:
  void fold(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights);
  std::vector<Eigen::Vector3d> directions_;
  std::vector<double> weights_;
};

// n-point Gauss–Legendre rule on [−1, 1] (nodes ascending), used by the product rule and tests.
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

}  // namespace angio::mechanics
