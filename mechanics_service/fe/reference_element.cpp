#include "mechanics_service/fe/reference_element.hpp"

#include <stdexcept>
#include <string>

namespace angio::mechanics {

std::vector<ReferenceElement> make_reference_elements(const geometry::HexMesh& mesh) {
  const auto rule = geometry::hex_gauss_rule(2);
  std::vector<ReferenceElement> out(mesh.element_count());
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const geometry::Hex8Coordinates x = mesh.element_coordinates(e);
    auto material_gradient = [&](const geometry::Vec3& xi, double& det) {
      const geometry::Hex8Gradient g = geometry::hex8_gradient(xi);
      const Eigen::Matrix3d jac = x.transpose() * g;  // ∂X/∂ξ
      det = jac.determinant();
      if (!(det > 0))
        throw std::invalid_argument("mesh: element " + std::to_string(e) +
                                    " has det(∂X/∂ξ) <= 0 (inverted or degenerate)");
      return geometry::Hex8Gradient(g * jac.inverse());
    };
    ReferenceElement& r = out[e];
    for (int q = 0; q < kGaussPoints; ++q) {
      double det = 0;
      r.shape[q] = geometry::hex8_shape(rule[q].xi);
      r.gradient[q] = material_gradient(rule[q].xi, det);
      r.weight[q] = rule[q].weight * det;
    }
    for (int c = 0; c < 8; ++c) {
      double det = 0;
      const auto& k = geometry::kHex8Corners[c];
      r.corner_gradient[c] = material_gradient(geometry::Vec3(k[0], k[1], k[2]), det);
    }
    double det = 0;
    r.centre_gradient = material_gradient(geometry::Vec3::Zero(), det);
  }
  return out;
}

}  // namespace angio::mechanics
