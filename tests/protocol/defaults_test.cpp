// The defaults against the model's numbers (model.md).
#include <gtest/gtest.h>

#include "protocol/defaults.hpp"

using namespace angio::protocol;

TEST(Defaults, MatchTheModel) {
  const auto m = default_mechanics_config();
  // a / seeding density = 7.44e-15 N·cm per fragment (model.md): 3.72e-12 MPa / 50 000 per ml.
  // 1 MPa = 100 N/cm², so a / (50 000 cm⁻³) in N·cm.
  EXPECT_NEAR(m.active_stress().magnitude() * 100.0 / 50000.0, 7.44e-15, 1e-19);
  EXPECT_NEAR(m.viscoelastic().relaxation_time() / m.viscoelastic().solve_time_step(), 1e-4, 1e-12);
  const auto g = default_growth_config();
  EXPECT_EQ(g.alignment_region_size(), 6);
  EXPECT_DOUBLE_EQ(g.growth_curve().amplitude(), 1900.0);
}
