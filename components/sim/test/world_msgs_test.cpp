#include "swarmsight/sim/world_msgs.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "swarmsight/mapping/cloud_decode.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::sim {
namespace {

TEST(WorldMsgs, VioOdometryIsInTheDronesOdomFrameWithTheTwistInTheBody) {
  VioSample v;
  v.drone = 2;
  v.p_W = {1, 2, 3};
  v.q_WB = quaternion_from_yaw(M_PI / 2);
  v.v_W = {0, 1, 0};  // flying along +y in W = body forward
  const auto m = vio_odometry(v, 12.5, {0.02, 0.0, 0.1});
  EXPECT_EQ(m.header().frame_id(), "drone_2/odom");
  EXPECT_EQ(m.child_frame_id(), "drone_2/base_link");
  EXPECT_DOUBLE_EQ(runtime::from_msg_time(m.header().stamp()), 12.5);
  EXPECT_DOUBLE_EQ(m.pose().pose().position().y(), 2.0);
  EXPECT_NEAR(m.twist().twist().linear().x(), 1.0, 1e-12);
  EXPECT_NEAR(m.twist().twist().linear().y(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.pose().covariance()[0], 0.02 * 0.02);
  EXPECT_DOUBLE_EQ(m.pose().covariance()[7], 1e-6);  // floored: a zero variance breaks consumers
  EXPECT_DOUBLE_EQ(m.pose().covariance()[14], 0.1 * 0.1);
}

TEST(WorldMsgs, DetectionsCarryTargetIdsAndSigmaSquaredCovariance) {
  const Eigen::Matrix3d N_O = 0.09 * Eigen::Matrix3d::Identity();  // the ideal model: sigma 0.3 m per axis
  const auto a =
      detection_array(1, 3.0, 7, {{0, Eigen::Vector3d(2, 0.5, 0), N_O}, {3, Eigen::Vector3d(1, -1, 0.2), N_O}}, false);
  EXPECT_EQ(a.observer_id(), 1u);
  EXPECT_EQ(a.seq(), 7u);
  EXPECT_EQ(a.header().frame_id(), "drone_1/base_link");
  ASSERT_EQ(a.detections().size(), 2u);
  EXPECT_EQ(a.detections()[1].target_id(), 3);
  EXPECT_DOUBLE_EQ(a.detections()[1].position_body().z(), 0.2);
  EXPECT_DOUBLE_EQ(a.detections()[0].covariance()[0], 0.09);
  EXPECT_DOUBLE_EQ(a.detections()[0].covariance()[4], 0.09);
  EXPECT_DOUBLE_EQ(a.detections()[0].covariance()[1], 0.0);
}

TEST(WorldMsgs, RealisticDetectionsAreAnonymousWithTheirOwnCovariance) {
  swarmsight::sim::SimDetection d;
  d.truth_id = 1;
  d.p_OT_O = Eigen::Vector3d(2.0, 0.5, 0.0);
  d.N_O << 0.09, 0.01, 0.0, 0.01, 0.02, 0.003, 0.0, 0.003, 0.01;
  swarmsight::sim::SimDetection fp = d;
  fp.truth_id = -1;  // a trunk
  const auto a = detection_array(2, 4.5, 9, {d, fp}, true);
  EXPECT_EQ(a.observer_id(), 2u);
  EXPECT_EQ(a.seq(), 9u);
  EXPECT_DOUBLE_EQ(runtime::from_msg_time(a.header().stamp()), 4.5);
  ASSERT_EQ(a.detections().size(), 2u);
  for (const auto& m : a.detections()) {
    EXPECT_EQ(m.target_id(), -1) << "no truth id on the wire";
    for (int k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(m.covariance()[k], d.N_O(k / 3, k % 3)) << "row-major, k = " << k;
  }
  EXPECT_DOUBLE_EQ(a.detections()[0].position_body().y(), 0.5);
  const auto named = detection_array(2, 4.5, 9, {d}, false);
  EXPECT_EQ(named.detections()[0].target_id(), 1) << "not anonymous: the truth id";
}

TEST(WorldMsgs, PlannedPathPosesAreShiftedAndStampedAtPlannedClockTimes) {
  std::vector<TrajectorySample> plan(2);
  plan[0].t = 1.0;
  plan[0].p_W = {0, 0, 1};
  plan[1].t = 1.2;
  plan[1].p_W = {0.2, 0, 1};
  const auto m = planned_path(plan, Eigen::Vector3d(0.1, -0.1, 0), "drone_0/odom", 5.0, 4.0);
  ASSERT_EQ(m.poses().size(), 2u);
  EXPECT_DOUBLE_EQ(m.poses()[1].pose().position().x(), 0.3);
  EXPECT_DOUBLE_EQ(m.poses()[1].pose().position().y(), -0.1);
  EXPECT_NEAR(runtime::from_msg_time(m.poses()[1].header().stamp()), 5.2, 1e-9);
  EXPECT_EQ(m.poses()[0].header().frame_id(), "drone_0/odom");
}

TEST(WorldMsgs, TheObstacleCloudDecodesWithTheMappersDecoder) {
  const std::vector<Eigen::Vector3d> pts{{1, 2, 3}, {-4.5, 0.25, 1.5}};
  const auto m = xyz_cloud(pts, "drone_3/odom", 2.0);
  mapping::CloudLayout layout{m.height(), m.width(), m.point_step(), m.row_step(), m.is_bigendian(), {}};
  for (const auto& f : m.fields()) layout.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
  const auto r = mapping::decode_xyz(layout, m.data().data(), m.data().size());
  ASSERT_TRUE(r.ok()) << r.error << " " << r.detail;
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_FLOAT_EQ(static_cast<float>(r.points[1].x()), -4.5f);
  EXPECT_FLOAT_EQ(static_cast<float>(r.points[1].z()), 1.5f);
  EXPECT_TRUE(xyz_cloud({}, "f", 1.0).data().empty());
}

TEST(WorldMsgs, TruthStateIsInTheWorldFrame) {
  DroneTruth tr;
  tr.p_WB = {5, 6, 1.5};
  tr.v_W = {1, 0, 0};
  tr.yaw = 0.3;
  const auto s = truth_state(4, tr, 9.0, 11, 0.1);
  EXPECT_EQ(s.header().frame_id(), "world");
  EXPECT_EQ(s.drone_id(), 4u);
  EXPECT_EQ(s.seq(), 11u);
  EXPECT_DOUBLE_EQ(s.yaw(), 0.3);
  EXPECT_DOUBLE_EQ(s.flight_yaw(), 0.1);
  EXPECT_NEAR(2.0 * std::atan2(s.pose().orientation().z(), s.pose().orientation().w()), 0.3, 1e-12);
}

}  // namespace
}  // namespace swarmsight::sim
