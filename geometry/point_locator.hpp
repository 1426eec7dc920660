#pragma once
// Point location on a hex8 mesh in its CURRENT configuration (reference + displacement):
// physical point -> (element, natural coordinates ξ). A uniform grid over the elements' bounding
// boxes gives the candidates; Newton on x(ξ) = p gives ξ. Exact for the trilinear map, so any
// field interpolated with the hex8 shape functions at the located ξ reproduces linear fields.
//
// Call order: construct from a mesh (optionally with a displacement), then locate() any number of
// times; after the mesh moves call update(u) (rebuilds the grid). Failure rules: a displacement
// of the wrong size throws std::invalid_argument; a point outside the mesh gives std::nullopt.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/hex_mesh.hpp"

namespace angio::geometry {

struct PointLocation {
  std::uint32_t element = 0;
  Vec3 xi = Vec3::Zero();
};

class PointLocator {
 public:
  // `tolerance` is how far outside [-1, 1] a natural coordinate may be and still count as inside,
  // so points on faces (and the tips the growth model cuts onto them) are found.
  explicit PointLocator(const HexMesh& mesh, double tolerance = 1e-9);
  PointLocator(const HexMesh& mesh, const std::vector<double>& displacement, double tolerance = 1e-9);

  void update(const std::vector<double>& displacement);

  // The element containing p; among several (p on a shared face) the lowest id wins, unless the
  // hint element contains p, which is tried first (the caller's last answer: points move little).
  // `exclude` names an element not to return (a walk looking for the NEXT element).
  std::optional<PointLocation> locate(const Vec3& p, std::int64_t hint = -1, std::int64_t exclude = -1) const;

  // Natural coordinates of p with respect to element e by Newton from `start` (nullopt when
  // Newton fails, e.g. far outside e; a start that fails is retried from ξ = 0). Does not check
  // the [-1, 1] range. A start near the answer (a walk along a segment) saves iterations; the
  // answer is the same to the Newton tolerance.
  std::optional<Vec3> natural_coordinates(std::uint32_t e, const Vec3& p,
                                          const Vec3& start = Vec3::Zero()) const;
  bool contains(const Vec3& xi) const;  // |ξ_i| <= 1 + tolerance

  const Hex8Coordinates& element_coordinates(std::uint32_t e) const { return coords_[e]; }
  Vec3 position(std::uint32_t e, const Vec3& xi) const { return hex8_map(coords_[e], xi); }
  const HexMesh& mesh() const { return *mesh_; }
  // Bounding box of the current configuration.
  const Vec3& lower() const { return lo_; }
  const Vec3& upper() const { return hi_; }
  double tolerance() const { return tol_; }

 private:
  void rebuild();
  std::optional<Vec3> newton_inverse(std::uint32_t e, const Vec3& p, const Vec3& start) const;
  std::array<int, 3> cell_of(const Vec3& p) const;

  const HexMesh* mesh_;
  double tol_;
  std::vector<double> u_;
  std::vector<Hex8Coordinates> coords_;
  std::vector<Vec3> box_lo_, box_hi_;
  Vec3 lo_, hi_, cell_size_;
  std::array<int, 3> cells_{1, 1, 1};
  std::vector<std::uint32_t> cell_start_;    // CSR: candidates of cell c are
  std::vector<std::uint32_t> cell_elements_;  // cell_elements_[cell_start_[c] .. cell_start_[c+1])
};

}  // namespace angio::geometry
