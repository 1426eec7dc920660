// The growth time schedule (model.md §3).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "model/growth_schedule.hpp"

using namespace angio::model;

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
