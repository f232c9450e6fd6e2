#include "swarmsight/estimation/pose_history.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/estimation/swarm_pose_history.hpp"

namespace swarmsight::estimation {
namespace {

PoseSample sample(double t, double x, double yaw) {
  PoseSample s;
  s.t = t;
  s.p_WB = Eigen::Vector3d(x, 2.0 * x, 1.0);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

double yaw_of(const Eigen::Quaterniond& q) { return yaw_from_quaternion(q.w(), q.x(), q.y(), q.z()); }

TEST(PoseHistory, InterpolatesPositionLinearlyAndOrientationBySlerp) {
  PoseHistory sut;
  sut.insert(sample(1.0, 0.0, 0.0));
  sut.insert(sample(2.0, 4.0, 1.0));

  const PoseLookup l = sut.at(1.25);

  ASSERT_EQ(l.outcome, PoseLookupOutcome::kOk);
  EXPECT_NEAR(l.pose.p_WB.x(), 1.0, 1e-12);
  EXPECT_NEAR(l.pose.p_WB.y(), 2.0, 1e-12);
  EXPECT_NEAR(yaw_of(l.pose.q_WB), 0.25, 1e-12);
  EXPECT_EQ(l.pose.t, 1.25);
}

TEST(PoseHistory, SlerpTakesTheShortWayAcrossPi) {
  PoseHistory sut;
  sut.insert(sample(0.0, 0.0, 3.0));
  sut.insert(sample(1.0, 0.0, -3.0));  // 0.28 rad apart through ±π
  const PoseLookup l = sut.at(0.5);
  ASSERT_EQ(l.outcome, PoseLookupOutcome::kOk);
  EXPECT_NEAR(std::abs(yaw_of(l.pose.q_WB)), kPi, 1e-9);
}

TEST(PoseHistory, ReturnsExactSampleAtItsTime) {
  PoseHistory sut;
  sut.insert(sample(1.0, 1.0, 0.0));
  sut.insert(sample(2.0, 3.0, 0.0));
  sut.insert(sample(3.0, 7.0, 0.0));
  EXPECT_NEAR(sut.at(2.0).pose.p_WB.x(), 3.0, 1e-15);
}

TEST(PoseHistory, ReportsQueryOlderThanHistoryAsTooOld) {
  PoseHistory sut;
  sut.insert(sample(5.0, 0.0, 0.0));
  sut.insert(sample(6.0, 1.0, 0.0));
  EXPECT_EQ(sut.at(4.9).outcome, PoseLookupOutcome::kTooOld);
  EXPECT_EQ(sut.counters().lookup_too_old, 1u);
}

TEST(PoseHistory, ReportsQueryNewerThanToleranceAsTooNew) {
  PoseHistoryParams p;
  p.future_tolerance = 0.05;
  PoseHistory sut(p);
  sut.insert(sample(5.0, 0.0, 0.0));
  sut.insert(sample(6.0, 1.0, 0.0));

  EXPECT_EQ(sut.at(6.1).outcome, PoseLookupOutcome::kTooNew);
  const PoseLookup held = sut.at(6.04);

  ASSERT_EQ(held.outcome, PoseLookupOutcome::kOk);
  EXPECT_EQ(held.pose.p_WB.x(), 1.0);  // held, not extrapolated
  EXPECT_EQ(sut.counters().lookup_too_new, 1u);
  EXPECT_EQ(sut.counters().lookup_ok, 1u);
}

TEST(PoseHistory, ReportsEmptyHistory) {
  PoseHistory sut;
  EXPECT_EQ(sut.at(1.0).outcome, PoseLookupOutcome::kEmpty);
  EXPECT_EQ(sut.counters().lookup_empty, 1u);
}

TEST(PoseHistory, SortsOutOfOrderInserts) {
  PoseHistory sut;
  sut.insert(sample(1.0, 0.0, 0.0));
  sut.insert(sample(3.0, 4.0, 0.0));
  EXPECT_EQ(sut.insert(sample(2.0, 10.0, 0.0)), PoseInsertOutcome::kOk);

  EXPECT_NEAR(sut.at(1.5).pose.p_WB.x(), 5.0, 1e-12);
  EXPECT_NEAR(sut.at(2.5).pose.p_WB.x(), 7.0, 1e-12);
  EXPECT_EQ(sut.counters().out_of_order, 1u);
}

TEST(PoseHistory, ReplacesSampleWithSameTime) {
  PoseHistory sut;
  sut.insert(sample(1.0, 0.0, 0.0));
  EXPECT_EQ(sut.insert(sample(1.0, 5.0, 0.0)), PoseInsertOutcome::kReplaced);
  EXPECT_EQ(sut.size(), 1u);
  EXPECT_EQ(sut.newest()->p_WB.x(), 5.0);
}

TEST(PoseHistory, PrunesSamplesOlderThanMaxAge) {
  PoseHistoryParams p;
  p.max_age = 1.0;
  PoseHistory sut(p);
  for (int k = 0; k <= 30; ++k) sut.insert(sample(0.1 * k, k, 0.0));
  EXPECT_NEAR(sut.oldest()->t, 2.0, 1e-9);
  EXPECT_EQ(sut.at(1.5).outcome, PoseLookupOutcome::kTooOld);
  EXPECT_EQ(sut.insert(sample(0.5, 0.0, 0.0)), PoseInsertOutcome::kTooOld);
  EXPECT_EQ(sut.counters().insert_too_old, 1u);
}

TEST(PoseHistory, KeepsAtMostCapacitySamples) {
  PoseHistoryParams p;
  p.capacity = 10;
  PoseHistory sut(p);
  for (int k = 0; k < 50; ++k) sut.insert(sample(0.001 * k, k, 0.0));
  EXPECT_EQ(sut.size(), 10u);
  EXPECT_NEAR(sut.oldest()->t, 0.040, 1e-12);
}

TEST(PoseHistory, RejectsNaNAndZeroQuaternion) {
  PoseHistory sut;
  PoseSample s = sample(1.0, 0.0, 0.0);
  s.p_WB.x() = std::nan("");
  EXPECT_EQ(sut.insert(s), PoseInsertOutcome::kInvalid);
  s = sample(1.0, 0.0, 0.0);
  s.q_WB = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_EQ(sut.insert(s), PoseInsertOutcome::kInvalid);
  EXPECT_EQ(sut.at(std::nan("")).outcome, PoseLookupOutcome::kInvalid);
  EXPECT_EQ(sut.counters().insert_invalid, 2u);
  EXPECT_EQ(sut.size(), 0u);
}

TEST(PoseHistory, LatestAtOrBeforeDoesNotInterpolate) {
  PoseHistory sut;
  sut.insert(sample(1.0, 1.0, 0.0));
  sut.insert(sample(2.0, 3.0, 0.0));
  EXPECT_EQ(sut.latest_at_or_before(1.9).pose.p_WB.x(), 1.0);
  EXPECT_EQ(sut.latest_at_or_before(2.0).pose.p_WB.x(), 3.0);
  EXPECT_EQ(sut.latest_at_or_before(0.5).outcome, PoseLookupOutcome::kTooOld);
}

TEST(PoseHistoryParams, RejectsNonPositiveMaxAge) {
  EXPECT_THROW(params::load<PoseHistoryParams>(YAML::Load("{max_age: 0}"), "pose_history"), params::ParamError);
}

class SwarmPoseHistoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sut.insert(1, sample(1.0, 0.0, 0.0));
    sut.insert(1, sample(2.0, 2.0, 1.0));
    sut.insert(2, sample(1.0, 10.0, 0.0));
    sut.insert(2, sample(2.0, 12.0, 0.0));
  }
  SwarmPoseHistory sut;
  Eigen::Vector3d z{1.0, 0.0, 0.0};
  Eigen::Matrix3d N = 0.01 * Eigen::Matrix3d::Identity();
};

TEST_F(SwarmPoseHistoryTest, BuildsMeasurementFromPosesAtImageTime) {
  sut.insert(1, sample(3.0, 50.0, 2.0));  // newer poses arrive before the late detection

  const MeasurementBuild b = sut.measurement_at(1, 2, 1.5, z, N);

  ASSERT_EQ(b.outcome, PoseLookupOutcome::kOk);
  EXPECT_NEAR(b.measurement.p_WO_vio.x(), 1.0, 1e-12);
  EXPECT_NEAR(b.measurement.p_WT_vio.x(), 11.0, 1e-12);
  EXPECT_NEAR(yaw_of(b.measurement.q_WO_vio), 0.5, 1e-12);
  EXPECT_EQ(b.measurement.observer, 1u);
  EXPECT_EQ(b.measurement.target, 2u);
  EXPECT_EQ(b.measurement.p_OT_O, z);
  EXPECT_EQ(sut.counters().built, 1u);
}

TEST_F(SwarmPoseHistoryTest, CountsDetectionOlderThanHistory) {
  EXPECT_EQ(sut.measurement_at(1, 2, 0.5, z, N).outcome, PoseLookupOutcome::kTooOld);
  EXPECT_EQ(sut.counters().too_old, 1u);
}

TEST_F(SwarmPoseHistoryTest, CountsDetectionNewerThanNewestPose) {
  EXPECT_EQ(sut.measurement_at(1, 2, 5.0, z, N).outcome, PoseLookupOutcome::kTooNew);
  EXPECT_EQ(sut.counters().too_new, 1u);
}

TEST_F(SwarmPoseHistoryTest, CountsDetectionOfDroneWithoutPoses) {
  EXPECT_EQ(sut.measurement_at(1, 7, 1.5, z, N).outcome, PoseLookupOutcome::kEmpty);
  EXPECT_EQ(sut.counters().unknown_drone, 1u);
}

TEST_F(SwarmPoseHistoryTest, ListsCandidatesExceptObserver) {
  const auto c = sut.candidates_at(1.5, 1);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].id, 2u);
  EXPECT_NEAR(c[0].p_WT_vio.x(), 11.0, 1e-12);
}

TEST_F(SwarmPoseHistoryTest, ForgetsRemovedDrone) {
  sut.remove(2);
  EXPECT_FALSE(sut.has_drone(2));
  EXPECT_EQ(sut.history(2), nullptr);
}

}  // namespace
}  // namespace swarmsight::estimation
