#include "swarmsight/common/stamped_history.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace swarmsight::common {
namespace {

struct Sample {
  double t = 0.0;
  int value = 0;
};

TEST(StampedHistory, KeepsSamplesSortedWithUniqueStamps) {
  StampedHistory<Sample> h;
  EXPECT_EQ(h.insert({1.0, 1}), StampedHistory<Sample>::Insert::kOk);
  EXPECT_EQ(h.insert({3.0, 3}), StampedHistory<Sample>::Insert::kOk);
  EXPECT_EQ(h.insert({2.0, 2}), StampedHistory<Sample>::Insert::kOutOfOrder);
  EXPECT_EQ(h.insert({2.0, 20}), StampedHistory<Sample>::Insert::kReplaced);
  ASSERT_EQ(h.size(), 3u);
  std::vector<double> t;
  for (const Sample& s : h) t.push_back(s.t);
  EXPECT_EQ(t, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(h.bracket(2.0).before->value, 20) << "the replacement is kept";
}

TEST(StampedHistory, BracketGivesTheNeighboursOfATime) {
  StampedHistory<Sample> h;
  for (int k = 0; k < 5; ++k) h.insert({static_cast<double>(k), k});
  auto b = h.bracket(2.5);
  ASSERT_TRUE(b.before && b.after);
  EXPECT_EQ(b.before->value, 2);
  EXPECT_EQ(b.after->value, 3);
  b = h.bracket(3.0);
  ASSERT_TRUE(b.before && b.after);
  EXPECT_EQ(b.before, b.after) << "an exact stamp is its own neighbour";
  b = h.bracket(-1.0);
  EXPECT_EQ(b.before, nullptr);
  EXPECT_EQ(b.after->value, 0);
  b = h.bracket(9.0);
  EXPECT_EQ(b.before->value, 4);
  EXPECT_EQ(b.after, nullptr);
  EXPECT_EQ(StampedHistory<Sample>().bracket(1.0).before, nullptr);
}

TEST(StampedHistory, NearestIsWithinTheTolerance) {
  StampedHistory<Sample> h;
  h.insert({1.0, 1});
  h.insert({1.01, 2});
  EXPECT_EQ(h.nearest(1.004, 0.01)->value, 1);
  EXPECT_EQ(h.nearest(1.006, 0.01)->value, 2);
  EXPECT_EQ(h.nearest(1.0 + 5e-7, 1e-6)->value, 1);
  EXPECT_EQ(h.nearest(1.005, 1e-6), nullptr);
  EXPECT_EQ(h.nearest(std::numeric_limits<double>::quiet_NaN(), 1.0), nullptr);
}

TEST(StampedHistory, PruneDropsOldAndExcessSamplesButKeepsAMinimum) {
  StampedHistory<Sample> h;
  for (int k = 0; k < 10; ++k) h.insert({static_cast<double>(k), k});
  h.prune(4.0);
  EXPECT_EQ(h.front().t, 4.0);
  h.prune(-1.0, 3);
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h.front().t, 7.0);
  h.prune(100.0, 100, 2);
  EXPECT_EQ(h.size(), 2u) << "min_keep";
  EXPECT_EQ(h.back().t, 9.0);
}

TEST(StampedPose, InterpolatesPositionLinearlyAndOrientationBySlerp) {
  const StampedPose a{0.0, {0, 0, 0}, Eigen::Quaterniond::Identity()};
  const StampedPose b{2.0, {2, 4, 0}, Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))};
  const StampedPose m = interpolate(a, b, 0.5);
  EXPECT_EQ(m.t, 0.5);
  EXPECT_TRUE(m.p_WB.isApprox(Eigen::Vector3d(0.5, 1.0, 0.0)));
  EXPECT_NEAR(Eigen::AngleAxisd(m.q_WB).angle(), 0.25, 1e-12);
  const StampedPose same = interpolate(a, a, 7.0);
  EXPECT_EQ(same.t, 7.0);
  EXPECT_EQ(same.p_WB, a.p_WB);
  EXPECT_FALSE(valid_pose({std::numeric_limits<double>::infinity(), {0, 0, 0}, Eigen::Quaterniond::Identity()}));
  EXPECT_FALSE(valid_pose({0.0, {0, 0, 0}, Eigen::Quaterniond(0, 0, 0, 0)}));
  EXPECT_TRUE(valid_pose(a));
}

}  // namespace
}  // namespace swarmsight::common
