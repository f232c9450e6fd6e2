#include "swarmsight/perception/camera_renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace swarmsight::perception {
namespace {

// Observer at the origin, 1.5 m high, looking along +x.
const Eigen::Vector3d kObserver(0.0, 0.0, 1.5);
const Eigen::Matrix3d kLevel = Eigen::Matrix3d::Identity();

Scene one_drone_at(const Eigen::Vector3d& p_WD) {
  Scene s;
  s.ground = false;
  s.drones.push_back({0, kObserver, kLevel, {0.15, 0.15, 0.05}});
  s.drones.push_back({7, p_WD, kLevel, {0.15, 0.15, 0.05}});
  return s;
}

CameraSimParams noiseless() {
  CameraSimParams p;
  p.depth_noise_k = 0.0;
  p.gray_noise = 0.0;
  return p;
}

TEST(CameraRenderer, ProducesImagesOfTheConfiguredSizeAndTypes) {
  CameraRenderer sut(CameraSimParams{}, CameraMount{});
  const RenderedFrame f = sut.render(one_drone_at({2.0, 0.0, 1.5}), 0, kObserver, kLevel);
  EXPECT_EQ(f.depth_m.type(), CV_32FC1);
  EXPECT_EQ(f.gray.type(), CV_8UC1);
  EXPECT_EQ(f.drone_id.type(), CV_32SC1);
  EXPECT_EQ(f.depth_m.cols, 640);
  EXPECT_EQ(f.depth_m.rows, 480);
}

TEST(CameraRenderer, DrawsTheNearestSurfaceOfADroneAheadAtItsDepth) {
  CameraRenderer sut(noiseless(), CameraMount{});
  const RenderedFrame f = sut.render(one_drone_at({2.0, 0.0, 1.5 + 0.02}), 0, kObserver, kLevel);
  // The camera sits 8 cm ahead of and 2 cm above the body centre, so the drone
  // centre projects onto the principal point and its front is at 2 - 0.08 - 0.15.
  const int u = 321, v = 243;
  EXPECT_EQ(f.drone_id.at<int>(v, u), 7);
  EXPECT_NEAR(f.depth_m.at<float>(v, u), 2.0 - 0.08 - 0.15, 1e-3);
}

TEST(CameraRenderer, DroneSilhouetteHasThePinholeWidth) {
  CameraRenderer sut(noiseless(), CameraMount{});
  const RenderedFrame f = sut.render(one_drone_at({2.08, 0.0, 1.52}), 0, kObserver, kLevel);
  const cv::Mat mask = f.drone_id == 7;
  const cv::Rect box = cv::boundingRect(mask);
  // 0.3 m at ~2 m: about fx * 0.3 / 2 = 58 px (slightly more: the rim is nearer).
  EXPECT_NEAR(box.width, 387.0 * 0.3 / 2.0, 3.0);
  EXPECT_NEAR(box.height, 387.0 * 0.1 / 2.0, 3.0);
}

TEST(CameraRenderer, MarksPixelsWithoutSurfaceAsZeroDepth) {
  CameraRenderer sut(CameraSimParams{}, CameraMount{});
  const RenderedFrame f = sut.render(one_drone_at({2.0, 0.0, 1.5}), 0, kObserver, kLevel);
  EXPECT_EQ(f.depth_m.at<float>(10, 10), 0.0f);
  EXPECT_EQ(f.drone_id.at<int>(10, 10), kNoDrone);
}

TEST(CameraRenderer, MarksSurfacesBeyondMaxDepthAsZeroButDrawsThemInGray) {
  CameraRenderer sut(noiseless(), CameraMount{});
  Scene s = one_drone_at({8.0, 0.0, 1.52});
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  EXPECT_EQ(f.depth_m.at<float>(243, 321), 0.0f);
  EXPECT_EQ(f.drone_id.at<int>(243, 321), 7);
  EXPECT_LT(f.gray.at<uint8_t>(243, 321), 100);  // the dark drone, not the sky
}

TEST(CameraRenderer, DoesNotDrawTheObserverItself) {
  CameraRenderer sut(noiseless(), CameraMount{});
  Scene s = one_drone_at({2.0, 0.0, 1.5});
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  EXPECT_EQ(cv::countNonZero(f.drone_id == 0), 0);
}

TEST(CameraRenderer, TreeInFrontOccludesTheDrone) {
  CameraRenderer sut(noiseless(), CameraMount{});
  Scene s = one_drone_at({3.0, 0.0, 1.52});
  s.trees.push_back({1.5, 0.0, 0.25, 0.0, 8.0});
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  EXPECT_EQ(cv::countNonZero(f.drone_id == 7), 0);
  // Front of the trunk: 1.5 - 0.25 - 0.08 ahead of the camera.
  EXPECT_NEAR(f.depth_m.at<float>(243, 321), 1.5 - 0.25 - 0.08, 2e-3);
}

TEST(CameraRenderer, GroundPlaneHasTheDepthOfItsRayIntersection) {
  CameraRenderer sut(noiseless(), CameraMount{});
  Scene s;
  s.ground = true;
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  // Bottom row, centre column: ray (0, b, 1) in C, camera 1.52 m above ground.
  const int v = 479;
  const double b = (v - 243.0) / 387.0;
  EXPECT_NEAR(f.depth_m.at<float>(v, 321), 1.52 / b, 1e-3);
}

TEST(CameraRenderer, DepthNoiseStdGrowsWithTheSquareOfDepth) {
  CameraSimParams p;
  p.depth_noise_k = 0.01;
  CameraRenderer sut(p, CameraMount{});
  Scene s;
  s.ground = false;
  s.trees.push_back({0.08 + 4.0 + 2.0, 0.0, 2.0, 0.0, 8.0});  // a wide trunk: front 4 m ahead of the camera
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  cv::Mat patch = f.depth_m(cv::Rect(300, 150, 40, 200));
  cv::Scalar mean, std;
  cv::meanStdDev(patch, mean, std);
  EXPECT_NEAR(mean[0], 4.0, 0.03);  // the trunk bulges towards the centre column
  EXPECT_NEAR(std[0], 0.01 * 16.0, 0.04);
}

TEST(CameraRenderer, SameSeedGivesTheSameFrames) {
  CameraRenderer a(CameraSimParams{}, CameraMount{});
  CameraRenderer b(CameraSimParams{}, CameraMount{});
  const Scene s = one_drone_at({2.0, 0.3, 1.4});
  const RenderedFrame fa = a.render(s, 0, kObserver, kLevel);
  const RenderedFrame fb = b.render(s, 0, kObserver, kLevel);
  EXPECT_EQ(cv::norm(fa.depth_m, fb.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.gray, fb.gray, cv::NORM_INF), 0.0);
}

TEST(CameraRenderer, RendersAnAllInvalidFrameForANaNPoseAndCountsIt) {
  CameraRenderer sut(CameraSimParams{}, CameraMount{});
  const RenderedFrame f =
      sut.render(one_drone_at({2.0, 0.0, 1.5}), 0, Eigen::Vector3d(std::nan(""), 0.0, 1.5), kLevel);
  EXPECT_EQ(cv::countNonZero(f.depth_m), 0);
  EXPECT_EQ(sut.bad_poses(), 1u);
}

TEST(CameraRenderer, SkipsAndCountsADroneWithNaNPosition) {
  CameraRenderer sut(noiseless(), CameraMount{});
  Scene s = one_drone_at({2.0, 0.0, 1.52});
  s.drones.push_back({9, Eigen::Vector3d(std::nan(""), 0.0, 0.0), kLevel, {0.15, 0.15, 0.05}});
  const RenderedFrame f = sut.render(s, 0, kObserver, kLevel);
  EXPECT_EQ(f.drone_id.at<int>(243, 321), 7);
  EXPECT_EQ(sut.bad_objects(), 1u);
}

TEST(DepthToMm, RoundsMetresToMillimetresAndKeepsInvalidZero) {
  cv::Mat m = (cv::Mat_<float>(1, 3) << 0.0f, 1.2344f, 2.5f);
  const cv::Mat sut = depth_to_mm(m);
  EXPECT_EQ(sut.type(), CV_16UC1);
  EXPECT_EQ(sut.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(sut.at<uint16_t>(0, 1), 1234);
  EXPECT_EQ(sut.at<uint16_t>(0, 2), 2500);
}

TEST(RandomForest, KeepsTreesClearOfTheGivenPoints) {
  ForestSpec spec;
  const auto sut = random_forest(spec, 42, {Eigen::Vector3d(10.0, 0.0, 1.5)});
  ASSERT_EQ(sut.size(), 75u);
  for (const auto& t : sut) EXPECT_GT(std::hypot(t.x - 10.0, t.y), spec.clearance + t.radius);
}

}  // namespace
}  // namespace swarmsight::perception
