#include "swarmsight/common/angles.hpp"

#include <gtest/gtest.h>

namespace swarmsight {
namespace {

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(0.0), 0.0, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);  // -pi is excluded, maps to +pi
  EXPECT_NEAR(wrap_angle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2.0 * kPi - 0.1), -0.1, 1e-12);
}

TEST(AngleDiff, TakesTheShortWayAcrossPi) {
  const double d170 = 170.0 * kPi / 180.0;
  EXPECT_NEAR(angle_diff(-d170, d170), 20.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(angle_diff(d170, -d170), -20.0 * kPi / 180.0, 1e-12);
}

TEST(YawFromQuaternion, RecoversPureYaw) {
  const double yaw = 2.5;
  EXPECT_NEAR(yaw_from_quaternion(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)), yaw, 1e-12);
}

}  // namespace
}  // namespace swarmsight
