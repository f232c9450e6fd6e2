#include "swarmsight/sim/obstacle_rays.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

Forest one_trunk(double x, double y, double r, double h) { return Forest({Tree{x, y, r, h}}); }

TEST(ObstacleRays, TheCentralRayEndsOnTheTrunkSurfaceFacingTheDrone) {
  const Forest f = one_trunk(4.0, 0.0, 0.3, 6.0);
  ObstacleFan fan;
  fan.rays_h = 3;  // -fov/2, 0, +fov/2
  fan.rays_v = 1;
  const auto ends = obstacle_ray_ends(f, Eigen::Vector3d(0, 0, 1.5), 0.0, fan);
  ASSERT_EQ(ends.size(), 3u);
  EXPECT_NEAR(ends[1].x(), 3.7, 1e-9);
  EXPECT_NEAR(ends[1].y(), 0.0, 1e-9);
  EXPECT_NEAR(ends[1].z(), 1.5, 1e-9);
}

TEST(ObstacleRays, ARayThatHitsNothingEndsOneMetreBeyondTheRange) {
  const Forest f = one_trunk(50.0, 0.0, 0.3, 6.0);
  ObstacleFan fan;
  fan.rays_h = 2;
  fan.rays_v = 1;
  fan.range = 8.0;
  for (const auto& p : obstacle_ray_ends(f, Eigen::Vector3d(0, 0, 1.5), 0.3, fan))
    EXPECT_NEAR((p - Eigen::Vector3d(0, 0, 1.5)).norm(), 9.0, 1e-9);
}

TEST(ObstacleRays, ATrunkBeyondTheRangeIsAFreeRay) {
  const Forest f = one_trunk(8.5, 0.0, 0.3, 6.0);  // surface at 8.2 m > 8 m
  ObstacleFan fan;
  fan.rays_h = 3;
  fan.rays_v = 1;
  EXPECT_NEAR(obstacle_ray_ends(f, Eigen::Vector3d(0, 0, 1.5), 0.0, fan)[1].x(), 9.0, 1e-9);
}

TEST(ObstacleRays, RaysAboveTheTrunkTopPassOver) {
  const Forest f = one_trunk(4.0, 0.0, 0.3, 1.0);  // 1 m tall trunk, drone at 1.5 m
  ObstacleFan fan;
  fan.rays_h = 3;
  fan.rays_v = 1;
  EXPECT_NEAR(obstacle_ray_ends(f, Eigen::Vector3d(0, 0, 1.5), 0.0, fan)[1].x(), 9.0, 1e-9);
}

TEST(ObstacleRays, TheFanFollowsTheHeadingAndOrdersAzimuthThenElevation) {
  const Forest f = one_trunk(0.0, 4.0, 0.3, 6.0);  // to the left (+y)
  ObstacleFan fan;
  fan.rays_h = 3;
  fan.rays_v = 3;
  const auto ends = obstacle_ray_ends(f, Eigen::Vector3d(0, 0, 1.5), M_PI / 2, fan);
  ASSERT_EQ(ends.size(), 9u);
  // Azimuth index 1 (centre), elevation index 1 (horizontal) is element 4.
  EXPECT_NEAR(ends[4].y(), 3.7, 1e-9);
  EXPECT_NEAR(ends[4].x(), 0.0, 1e-9);
  EXPECT_LT(ends[3].z(), 1.5);  // elevation index 0 points down
  EXPECT_GT(ends[5].z(), 1.5);
}

}  // namespace
}  // namespace swarmsight::sim
