#include "mechanics_service/fe/nodal_fields.hpp"

namespace angio::mechanics {

namespace {
geometry::Hex8Coordinates element_u(const geometry::HexMesh& mesh, const std::vector<double>& u, std::size_t e) {
  geometry::Hex8Coordinates ue;
  for (int a = 0; a < 8; ++a)
    for (int c = 0; c < 3; ++c) ue(a, c) = u[3 * mesh.elements[e][a] + c];
  return ue;
}
}  // namespace

NodalDeformation nodal_deformation(const geometry::HexMesh& mesh, const std::vector<ReferenceElement>& ref,
                                   const std::vector<double>& u) {
  const std::size_t nn = mesh.node_count();
  std::vector<Eigen::Matrix3d> sum(nn, Eigen::Matrix3d::Zero());
  std::vector<int> count(nn, 0);
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const auto ue = element_u(mesh, u, e);
    for (int c = 0; c < 8; ++c) {
      const auto n = mesh.elements[e][c];
      sum[n] += deformation_gradient(ue, ref[e].corner_gradient[c]);
      ++count[n];
    }
  }
  NodalDeformation out;
  out.deformation_gradient.resize(9 * nn);
  out.jacobian.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) {
    const Eigen::Matrix3d f = count[n] ? Eigen::Matrix3d(sum[n] / count[n]) : Eigen::Matrix3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.deformation_gradient[9 * n + 3 * i + j] = f(i, j);
    out.jacobian[n] = f.determinant();
  }
  return out;
}

std::vector<double> element_centre_jacobian(const geometry::HexMesh& mesh, const std::vector<ReferenceElement>& ref,
                                            const std::vector<double>& u) {
  std::vector<double> j(mesh.element_count());
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    j[e] = deformation_gradient(element_u(mesh, u, e), ref[e].centre_gradient).determinant();
  return j;
}

}  // namespace angio::mechanics
