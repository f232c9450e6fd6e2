#include "swarmsight/sim/kinematics.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

VehicleLimits limits() { return VehicleLimits{2.0, 1.5, kPi / 3.0, 0.3}; }

TEST(Kinematics, NeverExceedsTheSpeedLimit) {
  DroneTruth sut;
  for (int k = 0; k < 1000; ++k) {
    step_vehicle(sut, {10.0, 10.0, 0.0}, 0.0, limits(), 0.005);
    ASSERT_LE(sut.v_W.norm(), 2.0 + 1e-12);
  }
  EXPECT_NEAR(sut.v_W.norm(), 2.0, 1e-5);  // approached as a first-order response
}

TEST(Kinematics, NeverExceedsTheAccelerationLimit) {
  DroneTruth sut;
  const double dt = 0.005;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d v0 = sut.v_W;
    step_vehicle(sut, k < 200 ? Eigen::Vector3d(2.0, 0.0, 0.0) : Eigen::Vector3d(-2.0, 1.0, 0.0), 0.0, limits(), dt);
    ASSERT_LE((sut.v_W - v0).norm() / dt, 1.5 + 1e-9) << "step " << k;
  }
}

TEST(Kinematics, TurnsTowardTheYawSetpointAtTheLimitedRate) {
  DroneTruth sut;
  const double dt = 0.01;
  for (int k = 0; k < 75; ++k) step_vehicle(sut, Eigen::Vector3d::Zero(), kPi / 2.0, limits(), dt);
  EXPECT_NEAR(sut.yaw, kPi / 3.0 * 0.75, 1e-9);  // 0.75 s at pi/3 rad/s
  EXPECT_NEAR(sut.yaw_rate, kPi / 3.0, 1e-9);
  for (int k = 0; k < 200; ++k) step_vehicle(sut, Eigen::Vector3d::Zero(), kPi / 2.0, limits(), dt);
  EXPECT_NEAR(sut.yaw, kPi / 2.0, 1e-12);
  EXPECT_NEAR(sut.yaw_rate, 0.0, 1e-9);
}

TEST(Kinematics, TurnsTheShortWayAcrossPlusMinusPi) {
  DroneTruth sut;
  sut.yaw = 170.0 * kPi / 180.0;
  const double target = -170.0 * kPi / 180.0;
  for (int k = 0; k < 10; ++k) step_vehicle(sut, Eigen::Vector3d::Zero(), target, limits(), 0.01);
  // 0.1 s at 60 deg/s = 6 deg counter-clockwise: 176 deg, not back through 0.
  EXPECT_NEAR(sut.yaw, 176.0 * kPi / 180.0, 1e-9);
  for (int k = 0; k < 100; ++k) step_vehicle(sut, Eigen::Vector3d::Zero(), target, limits(), 0.01);
  EXPECT_NEAR(sut.yaw, target, 1e-9);
}

TEST(Kinematics, NonFiniteCommandHoldsVelocityAndYaw) {
  DroneTruth sut;
  sut.v_W = {1.0, 0.0, 0.0};
  sut.yaw = 0.3;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  step_vehicle(sut, {nan, 0.0, 0.0}, nan, limits(), 0.01);
  EXPECT_DOUBLE_EQ(sut.v_W.x(), 1.0);
  EXPECT_DOUBLE_EQ(sut.yaw, 0.3);
  EXPECT_NEAR(sut.p_WB.x(), 0.01, 1e-12);
  EXPECT_NEAR(sut.path_length, 0.01, 1e-12);
}

}  // namespace
}  // namespace swarmsight::sim
