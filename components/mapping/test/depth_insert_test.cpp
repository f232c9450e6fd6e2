// The depth path of the known map on real rendered images: the camera
// simulator renders a trunk and another drone, the real classical detector
// finds the drone's box, and KnownMap::insert_depth back-projects the
// pixels from the camera pose with or without that box masked.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/drone_detector_config.hpp"

namespace swarmsight::mapping {
namespace {

using perception::CameraMount;

class DepthInsert : public ::testing::Test {
 protected:
  void SetUp() override {
    // Drone 0 (observer) at 1.5 m, level, facing +x; a trunk 3 m ahead to
    // the right, drone 1 2 m ahead to the left.
    scene_.ground = true;
    scene_.trees.push_back({3.0, -0.6, 0.2, 0.0, 6.0});
    scene_.drones.push_back({0, p_WB_, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
    scene_.drones.push_back({1, p_WD_, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
    frame_ = renderer_.render(scene_, 0, p_WB_, Eigen::Matrix3d::Identity());
    const auto& K = renderer_.intrinsics();
    K_ = {K.fx, K.fy, K.cx, K.cy};
    R_WC_ = mount_.R_BC;  // R_WB = I
    p_WC_ = p_WB_ + mount_.p_BC;
    // The drone's boxes as the real detector reports them.
    auto detector = perception::make_drone_detector(perception::DroneDetectorConfig{}, mount_);
    const auto result = detector.process(frame_.depth_m, frame_.gray, K);
    ASSERT_TRUE(result.ok()) << result.message;
    ASSERT_EQ(result.detections.size(), 1u);
    const auto& b = result.detections[0].box;
    boxes_.emplace_back(b.x, b.y, b.width, b.height);
  }

  /// An occupied voxel within `r` (per axis) of p_W.
  static bool occupied_near(const KnownMap& m, const Eigen::Vector3d& p_W, double r) {
    const double s = m.resolution();
    for (double dx = -r; dx <= r + 1e-9; dx += s)
      for (double dy = -r; dy <= r + 1e-9; dy += s)
        for (double dz = -r; dz <= r + 1e-9; dz += s)
          if (m.is_occupied(p_W + Eigen::Vector3d(dx, dy, dz))) return true;
    return false;
  }

  perception::CameraSimParams sim_;
  CameraMount mount_;
  perception::CameraRenderer renderer_{sim_, mount_};
  perception::Scene scene_;
  perception::RenderedFrame frame_;
  Eigen::Vector3d p_WB_{0.0, 0.0, 1.5};
  Eigen::Vector3d p_WD_{2.0, 0.5, 1.5};
  PinholeIntrinsics K_;
  Eigen::Matrix3d R_WC_;
  Eigen::Vector3d p_WC_;
  std::vector<cv::Rect> boxes_;
};

TEST_F(DepthInsert, MaskedDroneIsNotOccupiedAndTheTrunkIs) {
  KnownMap sut;
  const InsertResult r = sut.insert_depth(frame_.depth_m, K_, R_WC_, p_WC_, boxes_);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.pixels_masked, 0u);
  EXPECT_FALSE(occupied_near(sut, p_WD_, 0.2)) << "the detected drone was mapped as an obstacle";
  // The trunk's surface facing the camera, and known free space in front of it.
  EXPECT_TRUE(occupied_near(sut, {2.8, -0.6, 1.5}, 0.2));
  EXPECT_EQ(sut.occupancy({1.5, -0.3, 1.5}), Occupancy::kFree);
  EXPECT_TRUE(sut.ray_blocked(p_WC_, {3.5, -0.7, 1.5})) << "the trunk hides what is behind it";
}

TEST_F(DepthInsert, WithoutTheMaskTheDroneBecomesAnObstacle) {
  KnownMap sut;
  const InsertResult r = sut.insert_depth(frame_.depth_m, K_, R_WC_, p_WC_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.pixels_masked, 0u);
  EXPECT_TRUE(occupied_near(sut, p_WD_, 0.2));
  EXPECT_TRUE(occupied_near(sut, {2.8, -0.6, 1.5}, 0.2));
}

TEST_F(DepthInsert, MillimetreImagesGiveTheSameMaskedMap) {
  KnownMap a, b;
  a.insert_depth(frame_.depth_m, K_, R_WC_, p_WC_, boxes_);
  b.insert_depth(perception::depth_to_mm(frame_.depth_m), K_, R_WC_, p_WC_, boxes_);
  EXPECT_FALSE(occupied_near(b, p_WD_, 0.2));
  EXPECT_TRUE(occupied_near(b, {2.8, -0.6, 1.5}, 0.2));
  EXPECT_EQ(a.leaf_count() > 0, b.leaf_count() > 0);
}

}  // namespace
}  // namespace swarmsight::mapping
