// hex8 basics against exact facts: partition of unity, nodal interpolation, exact volume and
// exact reproduction of linear fields.
#include <gtest/gtest.h>

#include <random>

#include "geometry/hex8.hpp"

using namespace angio::geometry;

TEST(Hex8, PartitionOfUnityAndKroneckerProperty) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 100; ++t) {
    Vec3 xi(u(rng), u(rng), u(rng));
    EXPECT_NEAR(hex8_shape(xi).sum(), 1.0, 1e-15);
    EXPECT_NEAR(hex8_gradient(xi).colwise().sum().norm(), 0.0, 1e-15);
  }
  for (int a = 0; a < 8; ++a) {
    Vec3 xi(kHex8Corners[a][0], kHex8Corners[a][1], kHex8Corners[a][2]);
    Hex8Shape n = hex8_shape(xi);
    for (int b = 0; b < 8; ++b) EXPECT_DOUBLE_EQ(n(b), a == b ? 1.0 : 0.0);
  }
}

TEST(Hex8, GradientMatchesFiniteDifference) {
  const Vec3 xi(0.3, -0.7, 0.2);
  const double h = 1e-6;
  Hex8Gradient g = hex8_gradient(xi);
  for (int d = 0; d < 3; ++d) {
    Vec3 p = xi, m = xi;
    p(d) += h; m(d) -= h;
    Hex8Shape fd = (hex8_shape(p) - hex8_shape(m)) / (2 * h);
    EXPECT_LT((fd - g.col(d)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(Hex8, DistortedElementVolumeAndLinearField) {
  // A distorted (non-parallelepiped) hex: volume by 2x2x2 Gauss is exact for trilinear maps;
  // compare with the divergence-theorem volume from a 3x3x3 rule.
  Hex8Coordinates x;
  x << 0, 0, 0, 2, 0.1, 0, 2.2, 1.9, 0.1, -0.1, 1.5, 0, 0.1, 0, 1, 1.8, 0.2, 1.2, 2.0, 2.1, 1.0, 0, 1.7, 0.9;
  double v3 = 0;
  for (const auto& q : hex_gauss_rule(3)) v3 += q.weight * hex8_jacobian(x, q.xi).determinant();
  EXPECT_NEAR(hex8_volume(x), v3, 1e-12 * v3);
  // A linear field f = c·x + d interpolated from nodal values equals itself at mapped points.
  const Vec3 c(0.3, -1.2, 2.5);
  Hex8Shape nodal;
  for (int a = 0; a < 8; ++a) nodal(a) = c.dot(x.row(a).transpose()) + 4.0;
  for (const auto& q : hex_gauss_rule(3)) {
    const Vec3 p = hex8_map(x, q.xi);
    EXPECT_NEAR(hex8_shape(q.xi).dot(nodal), c.dot(p) + 4.0, 1e-12);
  }
}
