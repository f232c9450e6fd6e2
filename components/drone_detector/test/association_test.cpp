#include "swarmsight/perception/association.hpp"

#include <cmath>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace swarmsight::perception
