#include "geometry/point_locator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace angio::geometry {

namespace {
// Sums grouped so that swapping x ↔ y swaps the operands of a single addition, which IEEE
// arithmetic leaves exact (the mirror-realisation checks compare a gel with its x ↔ y image).
double dot3(const Vec3& u, const Vec3& v) { return (u(0) * v(0) + u(1) * v(1)) + u(2) * v(2); }

Vec3 cross3(const Vec3& u, const Vec3& v) {
  return Vec3(u(1) * v(2) - u(2) * v(1), u(2) * v(0) - u(0) * v(2), u(0) * v(1) - u(1) * v(0));
}

// J⁻¹ r by the adjugate (3×3: cheaper than a pivoted LU): the rows of J⁻¹ are (j1 × j2, j2 × j0,
// j0 × j1)/det, det = j2·(j0 × j1), j the columns ∂x/∂ξ, ∂x/∂η, ∂x/∂ζ. A singular J gives a
// non-finite step, which the caller reads as "Newton failed".
Vec3 newton_step(const Mat3& jac, const Vec3& r) {
  const Vec3 j0 = jac.col(0), j1 = jac.col(1), j2 = jac.col(2);
  const Vec3 a = cross3(j1, j2), b = cross3(j2, j0), d = cross3(j0, j1);
  return Vec3(dot3(a, r), dot3(b, r), dot3(d, r)) / dot3(j2, d);
}
}  // namespace

PointLocator::PointLocator(const HexMesh& mesh, double tolerance)
    : PointLocator(mesh, std::vector<double>(3 * mesh.node_count(), 0.0), tolerance) {}

PointLocator::PointLocator(const HexMesh& mesh, const std::vector<double>& displacement, double tolerance)
    : mesh_(&mesh), tol_(tolerance) {
  if (mesh.element_count() == 0) throw std::invalid_argument("PointLocator: mesh has no elements");
  update(displacement);
}

void PointLocator::update(const std::vector<double>& displacement) {
  if (displacement.size() != 3 * mesh_->node_count())
    throw std::invalid_argument("PointLocator: displacement needs 3 values per node");
  u_ = displacement;
  rebuild();
}

void PointLocator::rebuild() {
  const std::size_t ne = mesh_->element_count();
  coords_.resize(ne);
  box_lo_.resize(ne);
  box_hi_.resize(ne);
  lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
  hi_ = -lo_;
  for (std::size_t e = 0; e < ne; ++e) {
    coords_[e] = mesh_->element_coordinates(e, u_);
    box_lo_[e] = coords_[e].colwise().minCoeff().transpose();
    box_hi_[e] = coords_[e].colwise().maxCoeff().transpose();
    lo_ = lo_.cwiseMin(box_lo_[e]);
    hi_ = hi_.cwiseMax(box_hi_[e]);
  }
  // About one element per cell: the grid follows the mesh's own resolution.
  const Vec3 extent = (hi_ - lo_).cwiseMax(1e-300);
  const double cell = std::cbrt(extent.prod() / double(ne));
  for (int d = 0; d < 3; ++d) {
    cells_[d] = std::clamp(int(std::ceil(extent(d) / cell)), 1, 1024);
    cell_size_(d) = extent(d) / cells_[d];
  }
  const std::size_t nc = std::size_t(cells_[0]) * cells_[1] * cells_[2];
  std::vector<std::uint32_t> count(nc + 1, 0);
  auto for_cells = [&](std::size_t e, auto&& f) {
    const auto a = cell_of(box_lo_[e]), b = cell_of(box_hi_[e]);
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i) f(std::size_t(i) + cells_[0] * (std::size_t(j) + cells_[1] * k));
  };
  for (std::size_t e = 0; e < ne; ++e) for_cells(e, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 0; c < nc; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_elements_.assign(count[nc], 0);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  // Elements enter their cells in id order, so candidate lists are sorted: "lowest id wins".
  for (std::size_t e = 0; e < ne; ++e)
    for_cells(e, [&](std::size_t c) { cell_elements_[fill[c]++] = std::uint32_t(e); });
}

std::array<int, 3> PointLocator::cell_of(const Vec3& p) const {
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d)
    c[d] = std::clamp(int(std::floor((p(d) - lo_(d)) / cell_size_(d))), 0, cells_[d] - 1);
  return c;
}

// The map is the shape functions' own, Σ N_a(ξ) x_a, not an expanded polynomial: on a face the
// opposite corners' N_a are exactly 0, so a point on a shared face has the same position and the
// same in/out answer from both elements. (An expanded form was tried: faster, but its rounding
// let face points drift by 1e-5 µm between a gel and its mirror image within two steps.)
std::optional<Vec3> PointLocator::natural_coordinates(std::uint32_t e, const Vec3& p, const Vec3& start) const {
  // A start far outside e must not make a point look outside: Newton fails from there, so retry
  // from the centre.
  auto xi = newton_inverse(e, p, start);
  if (!xi && !start.isZero()) xi = newton_inverse(e, p, Vec3::Zero());
  return xi;
}

std::optional<Vec3> PointLocator::newton_inverse(std::uint32_t e, const Vec3& p, const Vec3& start) const {
  const Hex8Coordinates& x = coords_[e];
  const double size = (box_hi_[e] - box_lo_[e]).norm();
  Vec3 xi = start;
  Vec3 r = hex8_map(x, xi) - p;  // the residual at xi, reused by the next iteration
  for (int it = 0; it < 30; ++it) {
    const Vec3 step = newton_step(hex8_jacobian(x, xi), r);
    if (!step.allFinite()) return std::nullopt;
    xi -= step;
    if (xi.cwiseAbs().maxCoeff() > 10) return std::nullopt;  // far outside: not this element
    if (step.cwiseAbs().maxCoeff() < 1e-14) return xi;
    r = hex8_map(x, xi) - p;
    if (r.norm() <= 1e-13 * size) return xi;
  }
  return std::nullopt;
}

bool PointLocator::contains(const Vec3& xi) const { return xi.cwiseAbs().maxCoeff() <= 1 + tol_; }

std::optional<PointLocation> PointLocator::locate(const Vec3& p, std::int64_t hint, std::int64_t exclude) const {
  if (!p.allFinite()) return std::nullopt;
  const double slack = 1e-9 * (hi_ - lo_).norm();
  auto in_box = [&](std::uint32_t e) {
    return (p.array() >= box_lo_[e].array() - slack).all() && (p.array() <= box_hi_[e].array() + slack).all();
  };
  auto try_element = [&](std::uint32_t e) -> std::optional<PointLocation> {
    if (std::int64_t(e) == exclude || !in_box(e)) return std::nullopt;
    auto xi = natural_coordinates(e, p);
    if (xi && contains(*xi)) return PointLocation{e, *xi};
    return std::nullopt;
  };
  if (hint >= 0 && std::size_t(hint) < coords_.size())
    if (auto loc = try_element(std::uint32_t(hint))) return loc;
  for (int d = 0; d < 3; ++d)
    if (p(d) < lo_(d) - slack || p(d) > hi_(d) + slack) return std::nullopt;
  const auto c = cell_of(p);
  const std::size_t cell = std::size_t(c[0]) + cells_[0] * (std::size_t(c[1]) + cells_[1] * c[2]);
  for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k)
    if (auto loc = try_element(cell_elements_[k])) return loc;
  return std::nullopt;
}

}  // namespace angio::geometry
