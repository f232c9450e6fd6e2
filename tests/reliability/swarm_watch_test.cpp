// The soak's judgement rests on ls_slope: slope and its standard error.
#include "swarm_watch.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace swarmsight::testing {
namespace {

TEST(LsSlope, ExactLineHasItsSlopeAndNoError) {
  const std::vector<double> x{0, 1, 2, 3, 4}, y{1, 3, 5, 7, 9};
  const SlopeFit f = ls_slope(x, y);
  EXPECT_DOUBLE_EQ(f.slope, 2.0);
  EXPECT_NEAR(f.se, 0.0, 1e-12);
}

TEST(LsSlope, StandardErrorMatchesTheTextbookFormula) {
  // y = 0.5 x + noise: se = sqrt(SSR / (n - 2) / Sxx), and the true slope lies within a few se.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x, y;
  for (int i = 0; i < 200; ++i) {
    x.push_back(i * 0.1);
    y.push_back(0.5 * i * 0.1 + noise(rng));
  }
  const SlopeFit f = ls_slope(x, y);
  // Sxx of 0, 0.1, ..., 19.9 is 200 * var(x) = 200 * (200^2 - 1) / 12 * 0.01; se ~ 1 / sqrt(Sxx).
  const double sxx = 200.0 * (200.0 * 200.0 - 1.0) / 12.0 * 0.01;
  EXPECT_NEAR(f.se, 1.0 / std::sqrt(sxx), 0.2 / std::sqrt(sxx));
  EXPECT_NEAR(f.slope, 0.5, 4.0 * f.se);
}

TEST(LsSlope, TooFewOrDegeneratePointsGiveZero) {
  EXPECT_EQ(ls_slope({}, {}).slope, 0.0);
  EXPECT_EQ(ls_slope({1}, {2}).slope, 0.0);
  const SlopeFit two = ls_slope({0, 1}, {0, 3});
  EXPECT_DOUBLE_EQ(two.slope, 3.0);
  EXPECT_EQ(two.se, 0.0) << "no residual degrees of freedom";
  EXPECT_EQ(ls_slope({2, 2, 2}, {1, 2, 3}).slope, 0.0) << "all x equal: no slope";
  EXPECT_DOUBLE_EQ(ls_slope({0, 1, 2, 3}, {0, 1}).slope, 1.0) << "the shorter series sets n";
}

}  // namespace
}  // namespace swarmsight::testing
