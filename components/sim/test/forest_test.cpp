#include "swarmsight/sim/forest.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

TEST(Forest, GeneratesTheRequestedNumberOfTrees) {
  ForestParams p;  // 75 trees in 100 x 25 m, as the authors
  ForestStats stats;
  const Forest sut = generate_forest(p, 1, &stats);
  EXPECT_EQ(sut.size(), 75u);
  EXPECT_EQ(stats.placed, 75);
  EXPECT_EQ(stats.requested, 75);
}

TEST(Forest, IsTheSameForTheSameSeedAndDiffersForAnother) {
  ForestParams p;
  const Forest a = generate_forest(p, 42), b = generate_forest(p, 42), c = generate_forest(p, 43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.trees()[i].x, b.trees()[i].x);
    EXPECT_EQ(a.trees()[i].y, b.trees()[i].y);
    EXPECT_EQ(a.trees()[i].radius, b.trees()[i].radius);
  }
  EXPECT_NE(a.trees()[0].x, c.trees()[0].x);
}

TEST(Forest, KeepsTrunksInsideTheRegionOutsideTheLaneAndApart) {
  ForestParams p;
  const Forest sut = generate_forest(p, 5);
  for (const auto& t : sut.trees()) {
    EXPECT_GE(t.x, p.x_min);
    EXPECT_LE(t.x, p.x_min + p.length);
    EXPECT_LE(std::abs(t.y), 0.5 * p.width + 1e-9);
    EXPECT_GE(std::abs(t.y) - t.radius, p.lane_half_width - 1e-9);
    EXPECT_GE(t.radius, p.radius_min);
    EXPECT_LE(t.radius, p.radius_max);
    EXPECT_GE(t.height, p.height_min);
    EXPECT_LE(t.height, p.height_max);
  }
  for (std::size_t i = 0; i < sut.size(); ++i)
    for (std::size_t j = i + 1; j < sut.size(); ++j) {
      const auto &a = sut.trees()[i], &b = sut.trees()[j];
      EXPECT_GE(std::hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius, p.min_gap - 1e-9);
    }
}

TEST(Forest, PlacesLaneTreesInsideTheLane) {
  ForestParams p;
  p.lane_trees = 3;
  ForestStats stats;
  const Forest sut = generate_forest(p, 9, &stats);
  int in_lane = 0;
  for (const auto& t : sut.trees()) in_lane += std::abs(t.y) < p.lane_half_width ? 1 : 0;
  EXPECT_EQ(in_lane, 3);
  EXPECT_EQ(stats.placed_in_lane, 3);
  EXPECT_EQ(sut.size(), 75u);
}

TEST(Forest, ReportsFewerTreesWhenTheyDoNotFit) {
  ForestParams p;
  p.trees = 1000;  // far more than fit 1 m apart in the two side bands
  ForestStats stats;
  const Forest sut = generate_forest(p, 1, &stats);
  EXPECT_LT(stats.placed, 1000);
  EXPECT_GT(stats.placed, 100);
  EXPECT_EQ(sut.size(), static_cast<std::size_t>(stats.placed));
}

TEST(Forest, DetectsContactOfADroneWithATrunk) {
  const Forest sut({Tree{5.0, 0.0, 0.2, 6.0}});
  EXPECT_TRUE(sut.contact({5.3, 0.0, 1.0}, 0.15).has_value());   // 0.3 < 0.35
  EXPECT_FALSE(sut.contact({5.4, 0.0, 1.0}, 0.15).has_value());  // 0.4 > 0.35
  EXPECT_FALSE(sut.contact({5.0, 0.0, 6.5}, 0.15).has_value());  // above the tree
  EXPECT_TRUE(sut.contact({5.0, -0.3, 6.1}, 0.15).has_value());  // just over the top edge, within radius
}

TEST(Forest, GivesTheClearanceToTheNearestTrunk) {
  const Forest sut({Tree{5.0, 0.0, 0.2, 6.0}, Tree{9.0, 0.0, 0.3, 6.0}});
  std::size_t index = 99;
  EXPECT_NEAR(sut.clearance({7.0, 0.0, 1.0}, 0.1, 5.0, &index), 1.6, 1e-12);  // 2 - 0.3 - 0.1 < 2 - 0.2 - 0.1
  EXPECT_EQ(sut.trees()[index].x, 9.0);
  EXPECT_TRUE(std::isinf(sut.clearance({7.0, 0.0, 1.0}, 0.1, 1.0)));
}

TEST(Forest, BlocksASegmentThroughATrunk) {
  const Forest sut({Tree{5.0, 0.0, 0.2, 6.0}});
  EXPECT_TRUE(sut.segment_blocked({3.0, 0.0, 1.0}, {7.0, 0.0, 1.0}));
  EXPECT_FALSE(sut.segment_blocked({3.0, 0.5, 1.0}, {7.0, 0.5, 1.0}));
  EXPECT_TRUE(sut.segment_blocked({3.0, 0.5, 1.0}, {7.0, 0.5, 1.0}, 0.4));  // inflated by a margin
  EXPECT_FALSE(sut.segment_blocked({3.0, 0.0, 7.0}, {7.0, 0.0, 7.0}));     // over the top
  EXPECT_FALSE(sut.segment_blocked({3.0, 0.0, 1.0}, {4.5, 0.0, 1.0}));     // ends before the trunk
}

}  // namespace
}  // namespace swarmsight::sim

namespace swarmsight::sim {
namespace {

constexpr double kFovH = 80.0 * 3.14159265358979323846 / 180.0;
constexpr double kFovV = 60.0 * 3.14159265358979323846 / 180.0;

TEST(ForestSurfacePoints, SeesTheFacingSideOfATrunkAheadWithinRangeAndFov) {
  const Forest sut({Tree{3.0, 0.0, 0.2, 6.0}});
  const Eigen::Vector3d p_WC(0.0, 0.0, 1.5);
  const auto points = sut.visible_surface_points(p_WC, 0.0, kFovH, kFovV, 5.0, 0.1);
  ASSERT_GT(points.size(), 50u);
  for (const auto& p : points) {
    EXPECT_NEAR(std::hypot(p.x() - 3.0, p.y()), 0.2, 1e-9);  // on the surface
    EXPECT_LT(p.x(), 3.0);                                   // the side facing the camera
    EXPECT_LE((p - p_WC).norm(), 5.0);
    EXPECT_LE(std::abs(p.z() - 1.5), std::tan(0.5 * kFovV) * p.x() + 1e-9);
  }
}

TEST(ForestSurfacePoints, SeesNothingBehindTheCameraOrOutOfRange) {
  const Forest sut({Tree{-3.0, 0.0, 0.2, 6.0}, Tree{9.0, 0.0, 0.2, 6.0}});
  EXPECT_TRUE(sut.visible_surface_points({0.0, 0.0, 1.5}, 0.0, kFovH, kFovV, 5.0, 0.1).empty());
  // Turned around, the first trunk is in view.
  EXPECT_FALSE(sut.visible_surface_points({0.0, 0.0, 1.5}, 3.14159265358979323846, kFovH, kFovV, 5.0, 0.1).empty());
}

TEST(ForestSurfacePoints, DropsPointsHiddenBehindAnotherTrunk) {
  const Forest sut({Tree{2.0, 0.0, 0.3, 6.0}, Tree{4.0, 0.0, 0.2, 6.0}});
  const auto with = sut.visible_surface_points({0.0, 0.0, 1.5}, 0.0, kFovH, kFovV, 5.0, 0.05, true);
  const auto without = sut.visible_surface_points({0.0, 0.0, 1.5}, 0.0, kFovH, kFovV, 5.0, 0.05, false);
  int far_with = 0, far_without = 0;
  for (const auto& p : with) far_with += p.x() > 3.0 ? 1 : 0;
  for (const auto& p : without) far_without += p.x() > 3.0 ? 1 : 0;
  EXPECT_GT(far_without, 0);
  EXPECT_EQ(far_with, 0);  // the 0.3 m trunk at 2 m hides the 0.2 m trunk at 4 m entirely
}

}  // namespace
}  // namespace swarmsight::sim
