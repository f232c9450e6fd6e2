// The frame tree's math: directions (tf parent -> child = pose of the child in
// the parent), the drift transform against the corrector, the REP 103 optical
// rotation, and when swarm/odom -> drone_<id>/odom is published.
#include <gtest/gtest.h>

#include <cmath>

#include "swarmsight/correction/corrector.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/correction/tf_frames.hpp"

namespace swarmsight::correction {
namespace {

Eigen::Quaterniond yaw(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }

TEST(TfFrames, SwarmToBaseThroughTheDriftEqualsTheCorrectedOdometry) {
  Corrector sut;
  DriftSample d;
  d.seq = 1;
  d.drift = {0.75, -0.5, 0.125};
  ASSERT_EQ(sut.offer(d), DriftVerdict::kOk);
  const Eigen::Vector3d p_WB(10.0, 2.0, 1.5);
  const auto X_SW = swarm_to_odom(3, d.drift, 1.0);
  const auto X_WB = odom_to_base(3, p_WB, yaw(0.7), 1.0);
  const auto X_SB = compose(X_SW, X_WB);
  EXPECT_EQ(X_SB.parent, "swarm/odom");
  EXPECT_EQ(X_SB.child, "drone_3/base_link");
  EXPECT_LT((X_SB.p_PC - sut.correct(p_WB)).norm(), 1e-12);
  EXPECT_LT(X_SB.q_PC.angularDistance(yaw(0.7)), 1e-12);
  // The drift transform is the inverse of the correction: the drone's VIO origin
  // sits at -d in the swarm frame.
  EXPECT_EQ(X_SW.parent, "swarm/odom");
  EXPECT_EQ(X_SW.child, "drone_3/odom");
  EXPECT_LT((X_SW.apply(Eigen::Vector3d::Zero()) + d.drift).norm(), 1e-15);
}

TEST(TfFrames, OpticalFrameLooksAlongTheBodyXAxisWithXRightAndYDown) {
  const perception::CameraMount mount;
  const auto st = camera_static_transforms(2, mount.p_BC, mount.R_BC, 0.0);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].parent, "drone_2/base_link");
  EXPECT_EQ(st[0].child, "drone_2/camera_link");
  EXPECT_EQ(st[1].parent, "drone_2/camera_link");
  EXPECT_EQ(st[1].child, "drone_2/camera_optical_frame");
  // camera_link: FLU at the optical centre.
  EXPECT_LT((st[0].p_PC - Eigen::Vector3d(0.08, 0.0, 0.02)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(st[0].q_PC.w(), 1.0);
  // The usual ROS optical rotation (x, y, z, w) = (-0.5, 0.5, -0.5, 0.5) (up to sign).
  const auto& q = st[1].q_PC;
  const double s = q.w() < 0 ? -1.0 : 1.0;
  EXPECT_NEAR(s * q.x(), -0.5, 1e-12);
  EXPECT_NEAR(s * q.y(), 0.5, 1e-12);
  EXPECT_NEAR(s * q.z(), -0.5, 1e-12);
  EXPECT_NEAR(s * q.w(), 0.5, 1e-12);
  const auto X_BO = compose(st[0], st[1]);
  const Eigen::Matrix3d R = X_BO.q_PC.toRotationMatrix();
  EXPECT_LT((R.col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);   // z_C = forward
  EXPECT_LT((R.col(0) + Eigen::Vector3d::UnitY()).norm(), 1e-12);   // x_C = right = -y_B
  EXPECT_LT((R.col(1) + Eigen::Vector3d::UnitZ()).norm(), 1e-12);   // y_C = down = -z_B
  // A point 2 m ahead of the camera on its axis is 2.08 m ahead of the body centre.
  EXPECT_LT((X_BO.apply({0, 0, 2.0}) - Eigen::Vector3d(2.08, 0.0, 0.02)).norm(), 1e-12);
}

TEST(TfFrames, InverseUndoesATransform) {
  const auto X = odom_to_base(1, {1.0, -2.0, 3.0}, yaw(-2.5), 4.0);
  const auto I = compose(X, inverse(X));
  EXPECT_LT(I.p_PC.norm(), 1e-12);
  EXPECT_LT(I.q_PC.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_EQ(inverse(X).parent, "drone_1/base_link");
}

TEST(TfFrames, OdomToBaseNormalisesTheVioQuaternion) {
  const auto X = odom_to_base(0, Eigen::Vector3d::Zero(), Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(X.q_PC.norm(), 1.0);
}

TEST(RateGate, PassesAtMostTheRateAndRestartsOnABackwardStamp) {
  RateGate sut(50.0);
  int passed = 0;
  for (int i = 0; i < 200; ++i) passed += sut.pass(i * 0.005);  // 1 s of 200 Hz
  EXPECT_EQ(passed, 50);
  EXPECT_TRUE(sut.pass(0.0));  // stamps went back: pass and restart
  EXPECT_FALSE(sut.pass(0.01));
  RateGate all(0.0);
  EXPECT_TRUE(all.pass(1.0));
  EXPECT_TRUE(all.pass(1.0));
}

TEST(DriftTfSchedule, PublishesFirstThenEveryPeriodOfStampTime) {
  DriftTfSchedule sut(1.0);
  const Eigen::Vector3d d(0.5, 0, 0);
  int published = 0;
  for (int i = 0; i <= 300; ++i) published += static_cast<int>(sut.on_sample(i * 0.01, d).size());
  EXPECT_EQ(published, 4);  // t = 0, 1, 2, 3
}

TEST(DriftTfSchedule, AChangeIsAStepBetweenTwoConsecutiveStamps) {
  DriftTfSchedule sut(1.0);
  const Eigen::Vector3d a(0.5, 0, 0), b(0.25, 0.1, 0);
  ASSERT_EQ(sut.on_sample(0.00, a).size(), 1u);
  EXPECT_TRUE(sut.on_sample(0.01, a).empty());
  EXPECT_TRUE(sut.on_sample(0.02, a).empty());
  const auto out = sut.on_sample(0.03, b);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[0].stamp, 0.02);  // the old drift where it was last used
  EXPECT_EQ(out[0].drift, a);
  EXPECT_DOUBLE_EQ(out[1].stamp, 0.03);
  EXPECT_EQ(out[1].drift, b);
  // Right after a periodic publication the old value is not sent twice at one stamp.
  DriftTfSchedule s2(1.0);
  ASSERT_EQ(s2.on_sample(0.0, a).size(), 1u);
  const auto out2 = s2.on_sample(0.01, b);
  ASSERT_EQ(out2.size(), 1u);
  EXPECT_EQ(out2[0].drift, b);
}

}  // namespace
}  // namespace swarmsight::correction
