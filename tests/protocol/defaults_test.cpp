// The growth time schedule (model.md §3) and a few defaults against the model's numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/defaults.hpp"

using namespace angio::protocol;

TEST(Schedule, PublishedSequenceHas46StepsEndingAtSixDays) {
  const auto t = published_step_times(6.0);
  ASSERT_EQ(t.size(), 46u);
  EXPECT_DOUBLE_EQ(t.back(), 6.0);
  EXPECT_NEAR(t[0], 0.0637 * std::exp(9.0957 / (1 + 2.6073)), 1e-15);
  for (std::size_t n = 1; n + 1 < t.size(); ++n)
    EXPECT_NEAR(t[n] - t[n - 1], 0.0637 * std::exp(9.0957 / (n + 1 + 2.6073)), 1e-12);
}

TEST(Schedule, FixedStepsClipTheLastStep) {
  const auto t = fixed_step_times(0.25, 1.1);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t[3], 1.0);
  EXPECT_DOUBLE_EQ(t[4], 1.1);
  EXPECT_EQ(fixed_step_times(0.5, 1.0).size(), 2u);
  EXPECT_THROW(fixed_step_times(0, 1), std::invalid_argument);
  EXPECT_THROW(published_step_times(-1), std::invalid_argument);
}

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
