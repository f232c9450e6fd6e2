#include "swarmsight/sim/vio_drift.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

Eigen::Vector3d drift_after(const VioParams& p, std::uint64_t seed, double distance, double ds) {
  VioDrift sut(p, seed);
  const int steps = static_cast<int>(std::lround(distance / ds));
  for (int k = 0; k < steps; ++k) sut.advance(ds, ds);  // 1 m/s
  return sut.drift();
}

TEST(VioDrift, StartsAtZero) {
  const VioDrift sut(VioParams{}, 3);
  EXPECT_TRUE(sut.drift().isZero());
  EXPECT_EQ(sut.yaw_drift(), 0.0);
}

TEST(VioDrift, DefaultDriftIsAboutOnePercentOfDistanceInXyAndHalfThatInZ) {
  const VioParams p;
  const Eigen::Vector3d sd = VioDrift::expected_variance(p, 100.0, 100.0).cwiseSqrt();
  EXPECT_GT(sd.x(), 0.8);  // ~0.93 m over 100 m
  EXPECT_LT(sd.x(), 1.1);
  EXPECT_NEAR(sd.z() / sd.x(), 0.5, 0.01);
}

TEST(VioDrift, DriftOverHundredMetresMatchesTheModelOverSeeds) {
  const VioParams p;
  const int seeds = 300;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int s = 0; s < seeds; ++s) {
    const Eigen::Vector3d d = drift_after(p, 1000 + s, 100.0, 0.01);
    sum += d;
    sum_sq += d.cwiseProduct(d);
  }
  const Eigen::Vector3d expected = VioDrift::expected_variance(p, 100.0, 100.0);
  // x and y pooled: 600 samples, the RMS has ~3% relative standard error; 12% is ~4 sigma.
  const double rms_xy = std::sqrt((sum_sq.x() + sum_sq.y()) / (2.0 * seeds));
  EXPECT_NEAR(rms_xy / std::sqrt(expected.x()), 1.0, 0.12);
  EXPECT_NEAR(std::sqrt(sum_sq.z() / seeds) / std::sqrt(expected.z()), 1.0, 0.17);
  // Zero mean: |mean| well below the spread (4 standard errors).
  EXPECT_LT(std::abs(sum.x() / seeds), 4.0 * std::sqrt(expected.x() / seeds));
}

TEST(VioDrift, DriftIsDominatedByASlowRateNotByNoise) {
  // Like a real VIO the drift keeps its direction over tens of metres: the
  // drift after 20 m predicts the drift after 40 m (correlation near 1).
  const VioParams p;
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (int s = 0; s < 200; ++s) {
    VioDrift sut(p, 50 + s);
    for (int k = 0; k < 2000; ++k) sut.advance(0.01, 0.01);
    const double a = sut.drift().x();
    for (int k = 0; k < 2000; ++k) sut.advance(0.01, 0.01);
    const double b = sut.drift().x();
    sxy += a * (b - a);
    sxx += a * a;
    syy += (b - a) * (b - a);
  }
  // Correlation of the first 20 m of drift with the next 20 m: a random walk would give ~0.
  EXPECT_GT(sxy / std::sqrt(sxx * syy), 0.7);
}

TEST(VioDrift, DoesNotDriftWithoutMotionByDefault) {
  VioDrift sut(VioParams{}, 4);
  for (int k = 0; k < 1000; ++k) sut.advance(0.0, 0.01);
  EXPECT_TRUE(sut.drift().isZero());
}

TEST(VioDrift, TimeRandomWalkDriftsWhileHovering) {
  VioParams p;
  p.random_walk_time = {0.01, 0.01, 0.01};
  VioDrift sut(p, 4);
  for (int k = 0; k < 1000; ++k) sut.advance(0.0, 0.01);
  EXPECT_GT(sut.drift().norm(), 0.0);
}

TEST(VioDrift, IsTheSameForTheSameSeed) {
  const VioParams p;
  EXPECT_EQ(drift_after(p, 11, 10.0, 0.01), drift_after(p, 11, 10.0, 0.01));
  EXPECT_NE(drift_after(p, 11, 10.0, 0.01), drift_after(p, 12, 10.0, 0.01));
}

TEST(VioDrift, YawDriftsOnlyWhenConfigured) {
  VioParams p;
  p.yaw_drift_rate_sigma = 0.001;
  VioDrift sut(p, 8);
  for (int k = 0; k < 1000; ++k) sut.advance(0.01, 0.01);
  EXPECT_NE(sut.yaw_drift(), 0.0);
  EXPECT_LT(std::abs(sut.yaw_drift()), 0.1);
}

}  // namespace
}  // namespace swarmsight::sim
