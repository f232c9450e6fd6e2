#include "swarmsight/mapping/known_map.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace swarmsight::mapping {
namespace {

// Camera at p_WC looking along +x of W: optical z -> W x, optical x (right)
// -> W -y, optical y (down) -> W -z.
Eigen::Matrix3d forward_camera() {
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(0, -1, 0);
  R_WC.col(1) = Eigen::Vector3d(0, 0, -1);
  R_WC.col(2) = Eigen::Vector3d(1, 0, 0);
  return R_WC;
}

PinholeIntrinsics small_intrinsics() { return {40.0, 40.0, 32.0, 24.0}; }

KnownMapParams dense_params() {
  KnownMapParams p;
  p.pixel_stride = 1;
  p.drone_mask_margin = 0;
  return p;
}

TEST(KnownMap, HugeFiniteCoordinatesAreOutsideTheMapNotUndefinedBehaviour) {
  // Found by tests/fuzz/observation_task_fuzz.cpp: 1e300 is a finite double
  // but float inf for octomap, whose key computation then overflowed an int.
  KnownMap map;
  map.set_box({-1, -1, 0}, {1, 1, 2}, false);
  const Eigen::Vector3d far(1e300, 0, 1);
  EXPECT_EQ(map.occupancy(far), Occupancy::kUnknown);
  EXPECT_FALSE(map.is_free_around(far, 0.5));
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(2e5, 0, 1)), Occupancy::kUnknown);
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(0, 0, 1)), Occupancy::kFree);
}

TEST(KnownMap, DepthInsertMarksWallOccupiedAndSpaceBeforeItFree) {
  KnownMap sut(dense_params());
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(4.1f));
  const auto r = sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.points_inserted, 48u * 64u);
  EXPECT_TRUE(sut.is_occupied({4.1, 0.0, 1.0}));
  EXPECT_TRUE(sut.is_occupied({4.1, 1.0, 1.5}));
  EXPECT_EQ(sut.occupancy({2.0, 0.0, 1.0}), Occupancy::kFree);
  EXPECT_EQ(sut.occupancy({1.0, 0.3, 1.1}), Occupancy::kFree);
}

TEST(KnownMap, SpaceBehindWallAndOutsideFovStaysUnknown) {
  KnownMap sut(dense_params());
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(4.1f));
  sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_EQ(sut.occupancy({6.0, 0.0, 1.0}), Occupancy::kUnknown);
  EXPECT_EQ(sut.occupancy({-2.0, 0.0, 1.0}), Occupancy::kUnknown);
  EXPECT_FALSE(sut.is_known({2.0, 0.0, 5.0}));
}

// The forward camera never sees behind its own drone; free_unknown_box makes
// the body's neighbourhood known free without overwriting what was seen.
TEST(KnownMap, FreeUnknownBoxFreesOnlyUnknownVoxels) {
  KnownMapParams p = dense_params();
  p.resolution = 0.3;
  KnownMap sut(p);
  const Eigen::Vector3d p_WB(0.05, 0.05, 1.05);
  EXPECT_FALSE(sut.is_free_around(p_WB, 0.25));
  sut.set_box({-0.59, 0.31, 1.21}, {-0.31, 0.59, 1.49}, /*occupied=*/true);  // a known obstacle voxel in the box
  const std::size_t marked = sut.free_unknown_box(p_WB - Eigen::Vector3d::Constant(0.5),
                                                   p_WB + Eigen::Vector3d::Constant(0.5));
  EXPECT_EQ(marked, 4u * 4u * 5u - 1u);  // x, y [-0.45, 0.55]: 4 voxels, z [0.55, 1.55]: 5; the obstacle kept
  EXPECT_TRUE(sut.is_free_around(p_WB, 0.25));
  EXPECT_TRUE(sut.is_occupied({-0.45, 0.45, 1.35}));
  EXPECT_EQ(sut.occupancy({-1.0, 0.0, 1.0}), Occupancy::kUnknown);  // outside the box
  EXPECT_EQ(sut.free_unknown_box(p_WB, p_WB - Eigen::Vector3d::Ones()), 0u);  // inverted box: nothing
}

// An image without any return (open space) clears free space only with
// no_return_free_range, and only up to it.
TEST(KnownMap, NoReturnPixelsClearFreeSpaceUpToTheirRange) {
  const cv::Mat empty(48, 64, CV_32FC1, cv::Scalar(0.0f));
  KnownMap off(dense_params());
  const auto r0 = off.insert_depth(empty, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_EQ(r0.no_return_rays, 0u);
  EXPECT_EQ(off.occupancy({2.0, 0.0, 1.0}), Occupancy::kUnknown);
  KnownMapParams p = dense_params();
  p.no_return_free_range = 3.0;
  KnownMap on(p);
  const auto r1 = on.insert_depth(empty, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  ASSERT_TRUE(r1.ok());
  EXPECT_EQ(r1.no_return_rays, 48u * 64u);
  EXPECT_EQ(on.occupancy({2.0, 0.0, 1.0}), Occupancy::kFree);
  EXPECT_EQ(on.occupancy({2.0, 0.5, 1.4}), Occupancy::kFree);
  EXPECT_EQ(on.occupancy({3.6, 0.0, 1.0}), Occupancy::kUnknown);  // beyond the range
  // A wall in the lower half: still occupied, and nothing behind it cleared.
  cv::Mat half = empty.clone();
  half.rowRange(24, 48).setTo(2.0f);
  KnownMap both(p);
  both.insert_depth(half, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_TRUE(both.is_occupied({2.0, 0.0, 0.8}));
  EXPECT_EQ(both.occupancy({2.7, 0.0, 0.6}), Occupancy::kUnknown);
}

TEST(KnownMap, MillimetreDepthImageGivesTheSameWall) {
  KnownMap sut(dense_params());
  const cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(4100));
  ASSERT_TRUE(sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0}).ok());
  EXPECT_TRUE(sut.is_occupied({4.1, 0.0, 1.0}));
  EXPECT_EQ(sut.occupancy({2.0, 0.0, 1.0}), Occupancy::kFree);
}

TEST(KnownMap, DepthBeyondMaxRangeOnlyClearsFreeSpace) {
  KnownMapParams p = dense_params();
  p.max_range = 3.0;
  KnownMap sut(p);
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(4.1f));
  sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_FALSE(sut.is_occupied({4.1, 0.0, 1.0}));
  EXPECT_EQ(sut.occupancy({2.0, 0.0, 1.0}), Occupancy::kFree);
}

TEST(KnownMap, DroneBoundingBoxIsNotMappedAsObstacle) {
  // Background wall at 6 m, a drone 2 m ahead filling pixels [24, 40) x [16, 32).
  cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(6.1f));
  const cv::Rect drone(24, 16, 16, 16);
  depth(drone).setTo(cv::Scalar(2.1f));
  KnownMap masked(dense_params());
  KnownMap unmasked(dense_params());

  const auto r = masked.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0}, {drone});
  unmasked.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});

  EXPECT_EQ(r.pixels_masked, 16u * 16u);
  EXPECT_TRUE(unmasked.is_occupied({2.1, 0.0, 1.0}));
  EXPECT_FALSE(masked.is_occupied({2.1, 0.0, 1.0}));
  EXPECT_TRUE(masked.is_occupied({6.1, 2.0, 1.0}));  // the wall beside it is still mapped
}

TEST(KnownMap, MaskMarginGrowsTheDroneBox) {
  cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(6.1f));
  const cv::Rect drone(24, 16, 16, 16);
  // The detector's box is 2 px too small on every side.
  depth(cv::Rect(22, 14, 20, 20)).setTo(cv::Scalar(2.1f));
  KnownMapParams p = dense_params();
  p.drone_mask_margin = 2;
  KnownMap sut(p);
  const auto r = sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0}, {drone});
  EXPECT_EQ(r.pixels_masked, 20u * 20u);
  EXPECT_FALSE(sut.is_occupied({2.1, 0.24, 1.0}));
}

TEST(KnownMap, StrideSubsamplesPixels) {
  KnownMapParams p = dense_params();
  p.pixel_stride = 4;
  KnownMap sut(p);
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(4.1f));
  const auto r = sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_EQ(r.points_inserted, 12u * 16u);
}

TEST(KnownMap, InvalidPixelsAreCountedAndSkipped) {
  KnownMap sut(dense_params());
  cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(4.1f));
  depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  depth.at<float>(0, 2) = 0.0f;
  depth.at<float>(0, 3) = 0.05f;  // below min_depth
  const auto r = sut.insert_depth(depth, small_intrinsics(), forward_camera(), {0, 0, 1.0});
  EXPECT_EQ(r.pixels_invalid, 4u);
  EXPECT_EQ(r.points_inserted, 48u * 64u - 4u);
}

TEST(KnownMap, RejectsBadImagesWithoutTouchingTheMap) {
  KnownMap sut(dense_params());
  const auto empty = sut.insert_depth(cv::Mat(), small_intrinsics(), forward_camera(), {0, 0, 1});
  const auto bytes = sut.insert_depth(cv::Mat(4, 4, CV_8UC1, cv::Scalar(3)), small_intrinsics(),
                                      forward_camera(), {0, 0, 1});
  const auto intr = sut.insert_depth(cv::Mat(4, 4, CV_32FC1, cv::Scalar(3.f)), {0, 40, 2, 2},
                                     forward_camera(), {0, 0, 1});
  const auto pose = sut.insert_depth(cv::Mat(4, 4, CV_32FC1, cv::Scalar(3.f)), small_intrinsics(),
                                     2.0 * forward_camera(), {0, 0, 1});
  EXPECT_EQ(empty.error, InsertError::kEmptyImage);
  EXPECT_EQ(bytes.error, InsertError::kUnsupportedType);
  EXPECT_STREQ(to_string(bytes.error), "insert_unsupported_type");
  EXPECT_STREQ(describe(bytes.error), "unsupported depth type (need CV_32FC1 or CV_16UC1)");
  EXPECT_EQ(intr.error, InsertError::kBadIntrinsics);
  EXPECT_EQ(pose.error, InsertError::kBadPose);
  EXPECT_EQ(sut.leaf_count(), 0u);
}

TEST(KnownMap, PointCloudInsertMarksHitsOccupied) {
  KnownMap sut(dense_params());
  std::vector<Eigen::Vector3d> pts;
  for (double y = -1.0; y <= 1.0; y += 0.1) pts.emplace_back(3.1, y, 1.0);
  pts.emplace_back(std::nan(""), 0.0, 0.0);
  const auto r = sut.insert_point_cloud(pts, {0.0, 0.0, 1.0});
  EXPECT_EQ(r.pixels_invalid, 1u);
  EXPECT_TRUE(sut.is_occupied({3.1, 0.5, 1.0}));
  EXPECT_EQ(sut.occupancy({1.5, 0.0, 1.0}), Occupancy::kFree);
}

// The soak's finding (docs/reliability.md, "Soak"): on a long straight
// flight every metre maps new space, so without keep_radius the octree
// grows with the distance flown.
TEST(KnownMap, ALongFlightKeepsOnlyTheNeighbourhoodWithinKeepRadius) {
  auto fly = [](double keep_radius, double distance) {
    KnownMapParams p;
    p.keep_radius = keep_radius;
    auto sut = std::make_unique<KnownMap>(p);
    for (double x = 0.0; x <= distance; x += 0.5) {
      std::vector<Eigen::Vector3d> pts;
      for (double y = -3.0; y <= 3.0; y += 0.25) pts.emplace_back(x + 6.0, y, 1.0);  // a wall 6 m ahead
      sut->insert_point_cloud(pts, {x, 0.0, 1.0});
    }
    return sut;
  };
  const auto short_flight = fly(20.0, 100.0), long_flight = fly(20.0, 300.0), unbounded = fly(0.0, 300.0);
  // Bounded: three times the distance, about the same map.
  EXPECT_LT(long_flight->leaf_count(), short_flight->leaf_count() * 3 / 2);
  EXPECT_GT(unbounded->leaf_count(), long_flight->leaf_count() * 2);
  // The neighbourhood is still known, the start is forgotten.
  EXPECT_TRUE(long_flight->is_occupied({306.0, 0.0, 1.0}));
  EXPECT_EQ(long_flight->occupancy({299.0, 0.0, 1.0}), Occupancy::kFree);
  EXPECT_EQ(long_flight->occupancy({6.0, 0.0, 1.0}), Occupancy::kUnknown);
  EXPECT_TRUE(unbounded->is_known({6.0, 0.0, 1.0}));  // (seen free by the later rays)
}

TEST(KnownMap, ForgetBeyondIgnoresANonFiniteCentreAndAZeroRadius) {
  KnownMap sut;
  sut.set_box({0, 0, 0}, {1, 1, 1}, true);
  const auto n = sut.leaf_count();
  EXPECT_EQ(sut.forget_beyond({NAN, 0, 0}, 1.0), 0u);
  EXPECT_EQ(sut.forget_beyond({0, 0, 0}, 0.0), 0u);
  EXPECT_EQ(sut.leaf_count(), n);
  EXPECT_GT(sut.forget_beyond({100, 0, 0}, 1.0), 0u);
  EXPECT_EQ(sut.leaf_count(), 0u);
}

TEST(KnownMap, RayThroughWallOfVoxelsIsBlocked) {
  KnownMap sut;
  sut.set_box({-1, -3, 0}, {5, 3, 2}, false);
  sut.set_box({2.0, -3, 0}, {2.2, 3, 2}, true);
  EXPECT_TRUE(sut.ray_blocked({0, 0, 1}, {4, 0.5, 1}));
  EXPECT_FALSE(sut.ray_blocked({0, 0, 1}, {1.5, 0.5, 1}));
}

TEST(KnownMap, UnknownSpaceDoesNotBlockARay) {
  KnownMap sut;
  sut.set_box({2.0, -3, 0}, {2.2, 3, 2}, true);
  EXPECT_FALSE(sut.ray_blocked({0, 0, 1}, {1.9, 0, 1}));
  EXPECT_FALSE(sut.ray_blocked({0, 0, 1}, {4, 0, 4}));  // passes above the wall
}

TEST(KnownMap, SetBoxCoversExactlyTheVoxelsInside) {
  KnownMap sut;
  sut.set_box({0.0, 0.0, 0.0}, {0.4, 0.2, 0.2}, true);
  EXPECT_TRUE(sut.is_occupied({0.1, 0.1, 0.1}));
  EXPECT_TRUE(sut.is_occupied({0.3, 0.1, 0.1}));
  EXPECT_FALSE(sut.is_known({0.5, 0.1, 0.1}));
  EXPECT_FALSE(sut.is_known({-0.1, 0.1, 0.1}));
}

TEST(KnownMap, FirstUnknownAlongSegmentIsAtTheFreeBoxBorder) {
  KnownMap sut;
  sut.set_box({-1, -1, 0}, {3, 1, 2}, false);
  const auto hit = sut.first_unknown_or_occupied({0, 0, 1}, {5, 0, 1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->x(), 3.1, 1e-6);
  EXPECT_FALSE(sut.first_unknown_or_occupied({0, 0, 1}, {2.9, 0, 1}).has_value());
}

TEST(KnownMap, FirstOccupiedAlongSegmentIsTheObstacle) {
  KnownMap sut;
  sut.set_box({-1, -1, 0}, {5, 1, 2}, false);
  sut.set_box({1.6, -1, 0}, {1.8, 1, 2}, true);
  const auto hit = sut.first_unknown_or_occupied({0, 0, 1}, {4, 0, 1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->x(), 1.7, 1e-6);
}

TEST(KnownMap, FreeAroundNeedsTheWholeNeighbourhoodKnownFree) {
  KnownMap sut;
  sut.set_box({-1, -1, 0}, {3, 1, 2}, false);
  EXPECT_TRUE(sut.is_free_around({0, 0, 1}, 0.25));
  EXPECT_TRUE(sut.is_free_around({2.9, 0, 1}, 0.0));
  EXPECT_FALSE(sut.is_free_around({2.9, 0, 1}, 0.25));  // reaches x = 3.1, unknown
  EXPECT_FALSE(sut.is_free_around({std::nan(""), 0, 1}, 0.25));
}

TEST(KnownMapParams, RejectsMinDepthNotBelowMaxRange) {
  KnownMapParams p;
  p.min_depth = 9.0;
  try {
    params::validate(p, "local_mapper");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_STREQ(e.what(), "local_mapper: parameter 'min_depth' = 9.000000 violates rule: < max_range");
  }
}

}  // namespace
}  // namespace swarmsight::mapping
