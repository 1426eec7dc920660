#include "mechanics_service/solver/reduced_tangent.hpp"

#include <algorithm>
#include <cmath>

namespace angio::mechanics {

ReducedTangent::ReducedTangent(const geometry::HexMesh& mesh, const DirichletConstraints& c)
    : mesh_(mesh), constraints_(c) {
  const auto n = Eigen::Index(c.free_count());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.element_count() * 576);
  auto dof = [&](std::size_t e, int p) { return c.free_index(3 * mesh.elements[e][p / 3] + p % 3); };
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int p = 0; p < 24; ++p)
      for (int q = 0; q < 24; ++q)
        if (dof(e, p) >= 0 && dof(e, q) >= 0) t.emplace_back(dof(e, p), dof(e, q), 1.0);
  k_.resize(n, n);
  k_.setFromTriplets(t.begin(), t.end());
  k_.makeCompressed();
  slot_.resize(mesh.element_count());
  in_frame_.assign(mesh.element_count(), false);
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int a = 0; a < 8; ++a) in_frame_[e] = in_frame_[e] || c.rotated(mesh.elements[e][a]);
  const int* outer = k_.outerIndexPtr();
  const int* inner = k_.innerIndexPtr();
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int p = 0; p < 24; ++p)
      for (int q = 0; q < 24; ++q) {
        const auto r = dof(e, p), col = dof(e, q);
        std::int64_t s = -1;
        if (r >= 0 && col >= 0) s = std::lower_bound(inner + outer[col], inner + outer[col + 1], int(r)) - inner;
        slot_[e][24 * q + p] = s;  // column-major slot of entry (p, q)
      }
}

ElementMatrix ReducedTangent::in_local_frames(std::size_t e, const ElementMatrix& k) const {
  ElementMatrix t = ElementMatrix::Identity();
  for (int a = 0; a < 8; ++a) {
    const auto n = mesh_.elements[e][a];
    if (constraints_.rotated(n)) t.block<3, 3>(3 * a, 3 * a) = constraints_.frame(n);
  }
  return t.transpose() * k * t;
}

bool ReducedTangent::assemble(const std::vector<ElementMatrix>& ke) {
  double* v = k_.valuePtr();
  std::fill(v, v + k_.nonZeros(), 0.0);
  double largest = 0, asym = 0;
  ElementMatrix rotated;
  for (std::size_t e = 0; e < ke.size(); ++e) {
    if (in_frame_[e]) rotated = in_local_frames(e, ke[e]);
    const double* k = in_frame_[e] ? rotated.data() : ke[e].data();  // column-major: k[24 q + p] = K(p, q)
    for (int i = 0; i < 576; ++i) {
      const auto s = slot_[e][i];
      if (s >= 0) v[s] += k[i];
    }
    largest = std::max(largest, ke[e].cwiseAbs().maxCoeff());
    asym = std::max(asym, (ke[e] - ke[e].transpose()).cwiseAbs().maxCoeff());
  }
  return asym <= 1e-12 * largest;
}

}  // namespace angio::mechanics
