#include "swarmsight/px4/frames.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::px4 {
namespace {

// R_WN and R_FB as matrices, written independently of frames.cpp's quaternions.
Eigen::Matrix3d ned_to_enu_matrix() {
  Eigen::Matrix3d rot;
  rot << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return rot;
}
Eigen::Matrix3d frd_to_flu_matrix() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

TEST(Px4Frames, NedAxesMapToEnuAxes) {
  EXPECT_EQ(ned_to_enu({1, 0, 0}), Eigen::Vector3d(0, 1, 0));   // north = ENU y
  EXPECT_EQ(ned_to_enu({0, 1, 0}), Eigen::Vector3d(1, 0, 0));   // east = ENU x
  EXPECT_EQ(ned_to_enu({0, 0, 1}), Eigen::Vector3d(0, 0, -1));  // down = −up
  EXPECT_EQ(frd_to_flu({1, 0, 0}), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(frd_to_flu({0, 1, 0}), Eigen::Vector3d(0, -1, 0));  // right = −left
  EXPECT_EQ(frd_to_flu({0, 0, 1}), Eigen::Vector3d(0, 0, -1));
}

TEST(Px4Frames, LevelAttitudesOnTheCompassPoints) {
  // Body FRD pointing north in NED (identity) = FLU body pointing north in ENU: yaw +90°.
  const Eigen::Quaterniond north = q_ned_frd_to_enu_flu(Eigen::Quaterniond::Identity());
  EXPECT_NEAR(yaw_from_quaternion(north.w(), north.x(), north.y(), north.z()), kPi / 2, 1e-15);
  EXPECT_NEAR(
      (north.toRotationMatrix() - Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(), 0.0,
      1e-15);
  for (double psi_N : {0.0, 0.5 * kPi, kPi, -0.5 * kPi, 0.3, -2.9}) {
    const Eigen::Quaterniond q_NF(Eigen::AngleAxisd(psi_N, Eigen::Vector3d::UnitZ()));
    const Eigen::Quaterniond q_WB = q_ned_frd_to_enu_flu(q_NF);
    const double psi_W = yaw_from_quaternion(q_WB.w(), q_WB.x(), q_WB.y(), q_WB.z());
    EXPECT_NEAR(angle_diff(psi_W, yaw_ned_to_enu(psi_N)), 0.0, 1e-12) << psi_N;
    EXPECT_NEAR(angle_diff(psi_N, wrap_angle(kPi / 2 - psi_W)), 0.0, 1e-12) << psi_N;
  }
}

TEST(Px4Frames, YawFormulaWrapsIntoMinusPiPi) {
  EXPECT_DOUBLE_EQ(yaw_enu_to_ned(0.0), kPi / 2);   // east
  EXPECT_DOUBLE_EQ(yaw_enu_to_ned(kPi / 2), 0.0);   // north
  EXPECT_DOUBLE_EQ(yaw_enu_to_ned(kPi), -kPi / 2);  // west
  EXPECT_DOUBLE_EQ(yaw_enu_to_ned(-kPi / 2), kPi);  // south: π, not −π
  EXPECT_NEAR(yaw_enu_to_ned(-3.0), wrap_angle(kPi / 2 + 3.0), 1e-15);
  for (double a = -kPi + 1e-3; a <= kPi; a += 0.01) {
    const double n = yaw_enu_to_ned(a);
    EXPECT_GT(n, -kPi);
    EXPECT_LE(n, kPi);
    EXPECT_NEAR(angle_diff(yaw_ned_to_enu(n), a), 0.0, 1e-12);
  }
}

TEST(Px4Frames, RandomRotationsMatchTheMatrixFormAndRoundTripTo1e12) {
  std::mt19937 rng(20);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Quaterniond q_NF = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Eigen::Quaterniond q_WB = q_ned_frd_to_enu_flu(q_NF);
    const Eigen::Matrix3d expect = ned_to_enu_matrix() * q_NF.toRotationMatrix() * frd_to_flu_matrix();
    EXPECT_LT((q_WB.toRotationMatrix() - expect).norm(), 1e-12);
    const Eigen::Quaterniond back = q_enu_flu_to_ned_frd(q_WB);
    EXPECT_LT(back.angularDistance(q_NF), 1e-12);
    EXPECT_GE(q_WB.w(), 0.0);
    // A body vector seen in the world agrees in both conventions.
    const Eigen::Vector3d v_F(n(rng), n(rng), n(rng));
    EXPECT_LT((q_WB * frd_to_flu(v_F) - ned_to_enu(q_NF * v_F)).norm(), 1e-12);
    const Eigen::Vector3d p(n(rng), n(rng), n(rng));
    EXPECT_LT((enu_to_ned(ned_to_enu(p)) - p).norm(), 1e-12);
    EXPECT_LT((flu_to_frd(frd_to_flu(p)) - p).norm(), 1e-12);
  }
}

Px4Odometry sample() {
  Px4Odometry o;
  o.timestamp_us = 5'000'000;
  o.p_N = {1.0, 2.0, -3.0};                                                             // 1 m north, 2 m east, 3 m up
  o.q_NF = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitZ()));  // facing east
  o.velocity_frame = 1;
  o.v = {0.0, 1.0, 0.0};    // 1 m/s east = forward
  o.w_F = {0.0, 0.0, 0.2};  // turning right (clockwise seen from above)
  o.position_variance = {0.01, 0.04, 0.09};
  o.orientation_variance = {0.001, 0.002, 0.003};
  o.velocity_variance = {0.1, 0.2, 0.3};
  return o;
}

TEST(Px4Frames, OdometryBecomesEnuFluWithItsVariances) {
  EnuOdometry out;
  ASSERT_EQ(convert_odometry(sample(), 0.5, out), OdometryOutcome::kOk);
  EXPECT_LT((out.p_WB - Eigen::Vector3d(2.0, 1.0, 3.0)).norm(), 1e-15);
  EXPECT_NEAR(yaw_from_quaternion(out.q_WB.w(), out.q_WB.x(), out.q_WB.y(), out.q_WB.z()), 0.0, 1e-12);  // east
  EXPECT_LT((out.v_B - Eigen::Vector3d(1.0, 0.0, 0.0)).norm(), 1e-12);   // forward in the body
  EXPECT_LT((out.w_B - Eigen::Vector3d(0.0, 0.0, -0.2)).norm(), 1e-15);  // clockwise = −z up
  EXPECT_DOUBLE_EQ(out.pose_covariance[0], 0.04);                        // ENU x = east = NED y
  EXPECT_DOUBLE_EQ(out.pose_covariance[7], 0.01);
  EXPECT_DOUBLE_EQ(out.pose_covariance[14], 0.09);
  EXPECT_DOUBLE_EQ(out.pose_covariance[35], 0.003);
  EXPECT_DOUBLE_EQ(out.twist_covariance[0], 0.3);
  EXPECT_FALSE(out.used_default_variance);
}

TEST(Px4Frames, BodyVelocityFrameIsTakenAsBody) {
  Px4Odometry o = sample();
  o.velocity_frame = 3;  // FRD body: 1 m/s to the right
  o.v = {0.0, 1.0, 0.0};
  EnuOdometry out;
  ASSERT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kOk);
  EXPECT_LT((out.v_B - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 1e-15);
}

TEST(Px4Frames, InvalidOdometryIsRefusedWithItsReason) {
  EnuOdometry out;
  Px4Odometry o = sample();
  o.p_N.x() = NAN;
  EXPECT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kNonFinite);
  o = sample();
  o.q_NF.w() = NAN;  // PX4: "first value NaN if invalid"
  EXPECT_STREQ(to_string(convert_odometry(o, 0.5, out)), "nan_odometry");
  o = sample();
  o.q_NF.coeffs() *= 2.0;
  EXPECT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kBadQuaternion);
  o = sample();
  o.pose_frame = 0;
  EXPECT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kUnknownFrame);
  o = sample();
  o.velocity_frame = 7;
  EXPECT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kUnknownFrame);
}

TEST(Px4Frames, NanVariancesTakeTheDefault) {
  Px4Odometry o = sample();
  o.position_variance.y() = NAN;
  o.orientation_variance.z() = -1.0;
  EnuOdometry out;
  ASSERT_EQ(convert_odometry(o, 0.5, out), OdometryOutcome::kOk);
  EXPECT_TRUE(out.used_default_variance);
  EXPECT_DOUBLE_EQ(out.pose_covariance[0], 0.5);  // ENU x = NED y
  EXPECT_DOUBLE_EQ(out.pose_covariance[7], 0.01);
  EXPECT_DOUBLE_EQ(out.pose_covariance[35], 0.5);
}

}  // namespace
}  // namespace swarmsight::px4
