#include <gtest/gtest.h>

#include <cmath>

#include "model/density_scale.hpp"

using namespace angio::model;

TEST(DensityScale, ContinuousAndOneAtReference) {
  DensityScaleParameters p;
  EXPECT_DOUBLE_EQ(density_scale(3.0, p), 1.0);
  // f(3) = -0.016 + 5.1605 e^{-1.5336}
  const double f3 = -0.016 + 5.1605 * std::exp(-0.5112 * 3.0);
  EXPECT_NEAR(density_factor(3.0, p), f3, 1e-15);
  EXPECT_NEAR(density_scale(3.0 + 1e-9, p), 1.0, 1e-8);
  const double h = 1e-6;
  EXPECT_NEAR(density_scale_derivative(2.0, p),
              (density_scale(2.0 + h, p) - density_scale(2.0 - h, p)) / (2 * h), 1e-8);
  // Clipped at zero for very dense gels: ln(5.1605/0.016)/0.5112 ≈ 11.3 mg/ml.
  EXPECT_EQ(density_scale(20.0, p), 0.0);
  p.released_code = true;
  EXPECT_EQ(density_scale(3.0, p), 1.0);
  EXPECT_NEAR(density_scale(3.0 + 1e-9, p), f3, 1e-8);  // the jump the paper's code had
}
