// The simulated depth camera that builds each drone's own known map.
#include "swarmsight/sim/depth_scan.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

TEST(DepthScan, RaysEndAtTheFirstTrunkOrTheGroundOrReturnNothing) {
  const Forest forest({Tree{3.0, 0.0, 0.2, 6.0}, Tree{-3.0, 0.0, 0.2, 6.0}});
  DepthScanParams p;
  const DepthScan sut = depth_scan(forest, {0.0, 0.0, 1.5}, 0.0, p);
  ASSERT_FALSE(sut.hits_W.empty());
  ASSERT_FALSE(sut.no_return_W.empty());
  bool trunk_ahead = false;
  for (const auto& h : sut.hits_W) {
    const bool on_ground = std::abs(h.z()) < 1e-9;
    const bool on_trunk = std::abs(std::hypot(h.x() - 3.0, h.y()) - 0.2) < 1e-9;
    EXPECT_TRUE(on_ground || on_trunk) << h.transpose();
    EXPECT_GT(h.x(), 0.0);  // the trunk behind is not in view
    if (on_trunk && std::abs(h.y()) < 1e-9 && std::abs(h.z() - 1.5) < 1e-9) {
      trunk_ahead = true;
      EXPECT_NEAR(h.x(), 2.8, 1e-9);
    }
  }
  EXPECT_TRUE(trunk_ahead);
  for (const auto& n : sut.no_return_W) EXPECT_NEAR((n - Eigen::Vector3d(0.0, 0.0, 1.5)).norm(), 10.0, 1e-9);
}

TEST(DepthScan, BadPoseGivesNothing) {
  const Forest forest;
  EXPECT_TRUE(depth_scan(forest, {NAN, 0.0, 1.0}, 0.0, DepthScanParams{}).hits_W.empty());
}

}  // namespace
}  // namespace swarmsight::sim
