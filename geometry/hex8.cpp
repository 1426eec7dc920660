#include "geometry/hex8.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace angio::geometry {

Hex8Shape hex8_shape(const Vec3& xi) {
  Hex8Shape n;
  for (int a = 0; a < 8; ++a) {
    const auto& c = kHex8Corners[a];
    n(a) = 0.125 * (1 + c[0] * xi(0)) * (1 + c[1] * xi(1)) * (1 + c[2] * xi(2));
  }
  return n;
}

Hex8Gradient hex8_gradient(const Vec3& xi) {
  Hex8Gradient g;
  for (int a = 0; a < 8; ++a) {
    const auto& c = kHex8Corners[a];
    const double f0 = 1 + c[0] * xi(0), f1 = 1 + c[1] * xi(1), f2 = 1 + c[2] * xi(2);
    g(a, 0) = 0.125 * c[0] * f1 * f2;
    g(a, 1) = 0.125 * c[1] * f0 * f2;
    g(a, 2) = 0.125 * c[2] * f0 * f1;
  }
  return g;
}

Vec3 hex8_map(const Hex8Coordinates& x, const Vec3& xi) {
  return x.transpose() * hex8_shape(xi);
}

Mat3 hex8_jacobian(const Hex8Coordinates& x, const Vec3& xi) {
  return x.transpose() * hex8_gradient(xi);
}

std::vector<QuadraturePoint> hex_gauss_rule(int n) {
  std::vector<double> p, w;
  switch (n) {
    case 1: p = {0.0}; w = {2.0}; break;
    case 2: p = {-1 / std::sqrt(3.0), 1 / std::sqrt(3.0)}; w = {1.0, 1.0}; break;
    case 3: p = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}; w = {5.0 / 9, 8.0 / 9, 5.0 / 9}; break;
    default: throw std::invalid_argument("hex_gauss_rule: 1, 2 or 3 points per direction");
  }
  std::vector<QuadraturePoint> rule;
  // ζ outermost, ξ innermost: the same order as the corners for n = 2.
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) rule.push_back({Vec3(p[i], p[j], p[k]), w[i] * w[j] * w[k]});
  return rule;
}

double hex8_volume(const Hex8Coordinates& x) {
  double v = 0;
  for (const auto& q : hex_gauss_rule(2)) v += q.weight * hex8_jacobian(x, q.xi).determinant();
  return v;
}

}  // namespace angio::geometry
