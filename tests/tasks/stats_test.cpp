// Sample statistics, Student t intervals and Welch's difference against hand computations and
// the printed t table.
#include "tandem/tasks/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tandem {
namespace {

// t quantiles from the standard table (4 to 7 significant digits as printed); 1e-6 covers them.
TEST(StatsTest, StudentTQuantilesMatchTheTable) {
  EXPECT_NEAR(student_t_quantile(0.975, 2.0), 4.302653, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 4.0), 2.776445, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 5.0), 2.570582, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 1e6), 1.959966, 1e-5);
}

// {1, 2, 4}: mean 7/3, s^2 = (16 + 1 + 25) / 9 / 2 = 7/3; 95 % half width t(0.975, 2) s / sqrt 3.
TEST(StatsTest, SampleStatsByHand) {
  const SampleStats s = sample_stats({1.0, 2.0, 4.0});
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean, 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.stddev, std::sqrt(7.0 / 3.0));
  const double half = 4.302653 * std::sqrt(7.0 / 3.0) / std::sqrt(3.0);
  EXPECT_NEAR(s.ci.low, 7.0 / 3.0 - half, 1e-5);
  EXPECT_NEAR(s.ci.high, 7.0 / 3.0 + half, 1e-5);
  const SampleStats one = sample_stats({2.5});
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_EQ(one.stddev, 0.0);
  EXPECT_TRUE(std::isnan(one.ci.low));
}

// a = {1, 2, 4}: s_a^2/n_a = 7/9; b = {3, 5, 6, 9}: mean 23/4, s_b^2 = 18.75 / 3 = 6.25,
// s_b^2/n_b = 25/16. Standard error sqrt(7/9 + 25/16) = sqrt(337)/12; Welch-Satterthwaite
// dof (337/144)^2 / ((7/9)^2/2 + (25/16)^2/3) = 4.9064.
TEST(StatsTest, WelchDifferenceByHand) {
  const WelchDifference d = welch_difference({1.0, 2.0, 4.0}, {3.0, 5.0, 6.0, 9.0});
  EXPECT_DOUBLE_EQ(d.difference, 23.0 / 4.0 - 7.0 / 3.0);
  EXPECT_NEAR(d.standard_error, std::sqrt(337.0) / 12.0, 1e-12);
  const double va = 7.0 / 9.0;
  const double vb = 25.0 / 16.0;
  const double dof = (va + vb) * (va + vb) / (va * va / 2.0 + vb * vb / 3.0);
  EXPECT_NEAR(d.dof, dof, 1e-12);
  EXPECT_NEAR(d.dof, 4.9064, 1e-4);
  // The half width is t(0.975, 4.906) standard errors: between the table's 5 and 4 dof values.
  const double t = (d.ci.high - d.difference) / d.standard_error;
  EXPECT_GT(t, 2.570582);
  EXPECT_LT(t, 2.776445);
  EXPECT_NEAR(d.ci.low, d.difference - t * d.standard_error, 1e-12);
  EXPECT_NEAR(t, student_t_quantile(0.975, dof), 1e-12);
}

TEST(StatsTest, WelchWithoutSpreadIsTheDifferenceItself) {
  const WelchDifference d = welch_difference({2.0, 2.0}, {3.0, 3.0});
  EXPECT_EQ(d.difference, 1.0);
  EXPECT_EQ(d.ci.low, 1.0);
  EXPECT_EQ(d.ci.high, 1.0);
  EXPECT_TRUE(std::isnan(welch_difference({1.0}, {2.0, 3.0}).ci.low));
}

TEST(StatsTest, MetricDirectionsByRuleAndException) {
  EXPECT_EQ(metric_direction("force_rms_n"), MetricDirection::kLowerIsBetter);
  EXPECT_EQ(metric_direction("final_yaw_error_deg"), MetricDirection::kLowerIsBetter);
  EXPECT_EQ(metric_direction("epochs_to_converge"), MetricDirection::kLowerIsBetter);
  EXPECT_EQ(metric_direction("full_contact_cycle"), MetricDirection::kLowerIsBetter);
  EXPECT_EQ(metric_direction("contact_fraction"), MetricDirection::kHigherIsBetter);
  EXPECT_EQ(metric_direction("min_obstacle_clearance_m"), MetricDirection::kHigherIsBetter);
  EXPECT_EQ(metric_direction("demo_height_gap_m"), MetricDirection::kNeither);
  EXPECT_EQ(metric_direction("time_PushChair_s"), MetricDirection::kNeither);
  EXPECT_EQ(metric_direction("frequency_hz"), MetricDirection::kNeither);
}

}  // namespace
}  // namespace tandem
