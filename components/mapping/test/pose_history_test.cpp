#include "swarmsight/mapping/pose_history.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace swarmsight::mapping {
namespace {

Eigen::Quaterniond yaw(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }

TEST(PoseHistory, InterpolatesBetweenTheSamplesAroundTheStamp) {
  PoseHistory sut(2.0);
  ASSERT_TRUE(sut.add(1.00, {0, 0, 1}, yaw(0.0)));
  ASSERT_TRUE(sut.add(1.01, {0.01, 0, 1}, yaw(0.02)));
  const auto p = sut.at(1.0025, 0.1);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->p_WB.x(), 0.0025, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(p->q_WB).angle(), 0.005, 1e-9);
}

TEST(PoseHistory, UsesTheNearestSampleWithinTheGapOtherwiseNothing) {
  PoseHistory sut(2.0);
  sut.add(1.0, {1, 0, 0}, yaw(0.0));
  ASSERT_TRUE(sut.at(1.05, 0.1));
  EXPECT_EQ(sut.at(1.05, 0.1)->p_WB.x(), 1.0);
  EXPECT_FALSE(sut.at(1.2, 0.1));
  EXPECT_FALSE(sut.at(0.8, 0.1));
  EXPECT_FALSE(sut.at(std::numeric_limits<double>::quiet_NaN(), 0.1));
}

TEST(PoseHistory, RefusesNanAndForgetsOldSamplesAndRestartsWhenTimeGoesBack) {
  PoseHistory sut(1.0);
  EXPECT_FALSE(sut.add(1.0, {std::nan(""), 0, 0}, yaw(0)));
  EXPECT_FALSE(sut.add(1.0, {0, 0, 0}, Eigen::Quaterniond(0, 0, 0, 0)));
  sut.add(1.0, {0, 0, 0}, yaw(0));
  sut.add(3.0, {0, 0, 0}, yaw(0));
  EXPECT_EQ(sut.size(), 1u) << "older than keep_s";
  sut.add(0.5, {0, 0, 0}, yaw(0));  // clock jumped back
  EXPECT_EQ(sut.size(), 1u);
  EXPECT_TRUE(sut.at(0.5, 0.01));
}

}  // namespace
}  // namespace swarmsight::mapping
