#include "swarmsight/perception/depth_rule.hpp"

#include <gtest/gtest.h>

namespace swarmsight::perception {
namespace {

DepthRuleParams no_offsets() {
  DepthRuleParams p;
  p.surface_to_centre = 0.0;
  p.depth_bias_k = 0.0;
  return p;
}

TEST(PositionFromBox, AveragesTheSmallestQuarterOfValidDepths) {
  // 4x2 box: depths 1..8 m -> the 25% smallest are 1 and 2 -> 1.5 m.
  cv::Mat depth = (cv::Mat_<float>(2, 4) << 1, 2, 3, 4, 5, 6, 7, 8) * 0.5f;
  CameraIntrinsics K{4, 2, 100.0, 100.0, 1.5, 0.5};
  DepthRuleParams p = no_offsets();
  p.max_depth = 10.0;
  const DepthRuleResult sut = position_from_box(depth, {0, 0, 4, 2}, cv::Mat(), K, p);
  ASSERT_TRUE(sut.ok());
  EXPECT_DOUBLE_EQ(sut.surface_depth, 0.75);
  EXPECT_EQ(sut.valid_pixels, 8);
  EXPECT_NEAR(sut.p_CT_C.z(), 0.75, 1e-12);
  EXPECT_NEAR(sut.p_CT_C.x(), 0.0, 1e-12);
}

TEST(PositionFromBox, IgnoresInvalidAndOutOfRangeDepths) {
  cv::Mat depth = (cv::Mat_<float>(1, 4) << 0.0f, 0.1f, 2.0f, 9.0f);
  CameraIntrinsics K{4, 1, 100.0, 100.0, 1.5, 0.0};
  DepthRuleParams p = no_offsets();
  p.min_valid_pixels = 1;
  const DepthRuleResult sut = position_from_box(depth, {0, 0, 4, 1}, cv::Mat(), K, p);
  ASSERT_TRUE(sut.ok());
  EXPECT_EQ(sut.valid_pixels, 1);
  EXPECT_DOUBLE_EQ(sut.surface_depth, 2.0);
}

TEST(PositionFromBox, UsesOnlyMaskedPixelsWhenAMaskIsGiven) {
  cv::Mat depth = (cv::Mat_<float>(1, 4) << 1.0f, 1.0f, 3.0f, 3.0f);
  cv::Mat mask = (cv::Mat_<uint8_t>(1, 4) << 0, 0, 255, 255);
  CameraIntrinsics K{4, 1, 100.0, 100.0, 1.5, 0.0};
  DepthRuleParams p = no_offsets();
  p.min_valid_pixels = 1;
  const DepthRuleResult sut = position_from_box(depth, {0, 0, 4, 1}, mask, K, p);
  EXPECT_DOUBLE_EQ(sut.surface_depth, 3.0);
}

TEST(PositionFromBox, AddsTheSurfaceOffsetAlongTheRay) {
  cv::Mat depth(10, 10, CV_32FC1, cv::Scalar(2.0f));
  CameraIntrinsics K{10, 10, 10.0, 10.0, 0.0, 4.5};  // box centre (4.5, 4.5): ray (0.45, 0, 1)
  DepthRuleParams p = no_offsets();
  p.surface_to_centre = 0.2;
  const DepthRuleResult sut = position_from_box(depth, {0, 0, 10, 10}, cv::Mat(), K, p);
  const Eigen::Vector3d ray = Eigen::Vector3d(0.45, 0.0, 1.0);
  const Eigen::Vector3d expected = 2.0 * ray + 0.2 * ray.normalized();
  EXPECT_LT((sut.p_CT_C - expected).norm(), 1e-6);
}

TEST(PositionFromBox, ReportsNoValidDepthForAnEmptyBox) {
  cv::Mat depth(10, 10, CV_32FC1, cv::Scalar(0.0f));
  const DepthRuleResult sut = position_from_box(depth, {2, 2, 4, 4}, cv::Mat(), CameraIntrinsics{}, DepthRuleParams{});
  EXPECT_EQ(sut.error, DepthRuleError::kNoValidDepth);
}

TEST(PositionFromBox, ClipsABoxPartlyOutsideTheImage) {
  cv::Mat depth(10, 10, CV_32FC1, cv::Scalar(1.0f));
  const DepthRuleResult sut = position_from_box(depth, {-5, -5, 10, 10}, cv::Mat(), CameraIntrinsics{}, no_offsets());
  ASSERT_TRUE(sut.ok());
  EXPECT_EQ(sut.valid_pixels, 25);
}

TEST(PositionFromBox, ReportsABoxCompletelyOutsideTheImage) {
  cv::Mat depth(10, 10, CV_32FC1, cv::Scalar(1.0f));
  const DepthRuleResult sut = position_from_box(depth, {20, 0, 5, 5}, cv::Mat(), CameraIntrinsics{}, no_offsets());
  EXPECT_EQ(sut.error, DepthRuleError::kBoxOutsideImage);
}

}  // namespace
}  // namespace swarmsight::perception
