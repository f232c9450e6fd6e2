#include "swarmsight/perception/association.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace swarmsight::perception {
namespace {

Detection detection_at(const Eigen::Vector3d& p, double sigma = 0.05) {
  Detection d;
  d.p_BT_B = p;
  d.cov_B = Eigen::Matrix3d::Identity() * sigma * sigma;
  return d;
}

TargetPrediction predicted(int id, const Eigen::Vector3d& p, double sigma = 0.2) {
  return {id, p, Eigen::Matrix3d::Identity() * sigma * sigma};
}

TEST(AssociateDetections, GivesEachDetectionTheIdOfTheNearestPrediction) {
  std::vector<Detection> sut = {detection_at({2.0, 0.5, 0.0}), detection_at({3.0, -0.5, 0.0})};
  const auto stats = associate_detections(
      sut, {predicted(7, {3.1, -0.4, 0.0}), predicted(4, {1.9, 0.6, 0.1})}, AssociationParams{});
  EXPECT_EQ(sut[0].target_id, 4);
  EXPECT_EQ(sut[1].target_id, 7);
  EXPECT_EQ(stats.assigned, 2);
}

TEST(AssociateDetections, LeavesADetectionOutsideTheGateAnonymous) {
  std::vector<Detection> sut = {detection_at({2.0, 0.0, 0.0})};
  const auto stats = associate_detections(sut, {predicted(3, {2.0, 2.0, 0.0})}, AssociationParams{});
  EXPECT_EQ(sut[0].target_id, kAnonymousTarget);
  EXPECT_EQ(stats.unassigned, 1);
}

TEST(AssociateDetections, AssignsATargetToOneDetectionOnly) {
  std::vector<Detection> sut = {detection_at({2.3, 0.0, 0.0}), detection_at({2.05, 0.0, 0.0})};
  associate_detections(sut, {predicted(5, {2.0, 0.0, 0.0})}, AssociationParams{});
  EXPECT_EQ(sut[0].target_id, kAnonymousTarget);
  EXPECT_EQ(sut[1].target_id, 5);
}

TEST(AssociateDetections, SkipsAndCountsNonFinitePredictions) {
  std::vector<Detection> sut = {detection_at({2.0, 0.0, 0.0})};
  const auto stats = associate_detections(
      sut, {predicted(1, {std::nan(""), 0.0, 0.0}), predicted(2, {2.0, 0.1, 0.0})}, AssociationParams{});
  EXPECT_EQ(stats.invalid_predictions, 1);
  EXPECT_EQ(sut[0].target_id, 2);
}

SharedState shared(int id, double t, Eigen::Vector3d p, double yaw = 0.0, Eigen::Vector3d v = Eigen::Vector3d::Zero()) {
  SharedState s;
  s.id = id;
  s.t = t;
  s.p_WB = p;
  s.R_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.v_WB = v;
  return s;
}

TEST(PredictTargets, RelativePositionsInTheObserversBodyFrameAtTheImageTime) {
  // Observer 1 yawed 90 deg at (1, 1, 1.5); drone 2 at (1, 3, 1.5) sampled
  // 0.1 s before the image while flying +x at 1 m/s: at the image it is 2 m
  // ahead and 0.1 m to the right of the observer.
  const auto sut = predict_targets({shared(1, 10.0, {1, 1, 1.5}, M_PI / 2), shared(2, 9.9, {1, 3, 1.5}, 0.0, {1, 0, 0})},
                                   1, 10.0, 0.5, 0.5);
  ASSERT_EQ(sut.size(), 1u);
  EXPECT_EQ(sut[0].id, 2);
  EXPECT_TRUE(sut[0].p_BT_B.isApprox(Eigen::Vector3d(2.0, -0.1, 0.0), 1e-9)) << sut[0].p_BT_B.transpose();
  EXPECT_TRUE(sut[0].cov_B.isApprox(0.25 * Eigen::Matrix3d::Identity()));
}

TEST(PredictTargets, NothingWithoutAFreshOwnStateAndStaleOthersAreSkipped) {
  EXPECT_TRUE(predict_targets({shared(2, 10.0, {1, 0, 0})}, 1, 10.0, 0.5, 0.5).empty());
  EXPECT_TRUE(predict_targets({shared(1, 9.0, {0, 0, 0}), shared(2, 10.0, {1, 0, 0})}, 1, 10.0, 0.5, 0.5).empty());
  const auto sut = predict_targets({shared(1, 10.0, {0, 0, 0}), shared(2, 9.0, {1, 0, 0}), shared(3, 10.2, {2, 0, 0})},
                                   1, 10.0, 0.5, 0.5);
  ASSERT_EQ(sut.size(), 1u);
  EXPECT_EQ(sut[0].id, 3);
}

}  // namespace
}  // namespace swarmsight::perception
