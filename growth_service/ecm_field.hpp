#pragma once
// The extracellular matrix on the shared mesh nodes (model.md §2): a unit fibril direction θ_j
// and a collagen density ρ_j per node, their reference values θ0, ρ0, and the interpolation of
// Eqs. (1)-(2) with the hex8 shape functions.
//
// Call order: construct, then either seed_random_fibrils() or set_fibrils() (θ0 = θ), then any
// number of interpolations and deform() calls. deform() takes the TOTAL F and J per node.
// Failure rules: sizes that do not match the node count, J <= 0 or a non-finite F throw
// std::invalid_argument.
#include <array>
#include <cstdint>
#include <vector>

#include "geometry/hex8.hpp"
#include "growth_service/growth_parameters.hpp"
#include "growth_service/random.hpp"

namespace angio::growth {

using geometry::Mat3;
using geometry::Vec3;

// The 2015 code's fibril update at one node: it visits the node once per adjacent element, applies
// the TOTAL F to the fibril as it stands and keeps the running pairwise average with what the
// previous visit left, θ ← normalise((θ + normalise(F θ))/2); the first visit sets θ = normalise(F θ).
// (The code uses each element's own corner F; the nodal average F stands in for all of them.)
Vec3 released_code_fibril(const Mat3& f, const Vec3& theta, int visits);

class EcmField {
 public:
  EcmField() = default;
  EcmField(std::size_t node_count, double initial_density);

  void seed_random_fibrils(Random& rng);  // θ0_j uniform on the sphere, node order
  void set_fibrils(const std::vector<Vec3>& theta);
  // θ0 of node image[j] becomes θ0_j with its x and y swapped, exactly (no renormalisation), so
  // the field is the bitwise mirror image of the seeded one. image must be a permutation.
  void mirror_fibrils_xy(const std::vector<std::uint32_t>& image);
  void set_density(const std::vector<double>& rho);  // also sets ρ0

  // Eq. (1): θ(x) = normalise(Σ N_j θ_j); zero when the nodal axes cancel (no guidance there).
  Vec3 fibril_at(const std::array<std::uint32_t, 8>& element, const geometry::Hex8Shape& n) const;
  // Eq. (2): ρ(x) = Σ N_j ρ_j.
  double density_at(const std::array<std::uint32_t, 8>& element, const geometry::Hex8Shape& n) const;

  // Eqs. (22)-(23) with F, J the total deformation (row-major 9 per node, 1 per node).
  // `visits` (TotalFCompounding only): elements adjacent to each node, the 2015 code's passes.
  void deform(const std::vector<double>& deformation_gradient, const std::vector<double>& jacobian,
              FibrilUpdate mode, const std::vector<std::uint8_t>& visits = {});

  std::size_t node_count() const { return theta_.size(); }
  const std::vector<Vec3>& fibrils() const { return theta_; }
  const std::vector<Vec3>& reference_fibrils() const { return theta0_; }
  const std::vector<double>& density() const { return rho_; }
  const std::vector<double>& reference_density() const { return rho0_; }

  // Whole state, for checkpoints (the previous F is kept for the compounding mode).
  std::vector<double> serialize() const;
  void deserialize(const std::vector<double>& data);

 private:
  std::vector<Vec3> theta0_, theta_;
  std::vector<double> rho0_, rho_;
  std::vector<Mat3> previous_f_;
  std::vector<double> previous_j_;
};

}  // namespace angio::growth
