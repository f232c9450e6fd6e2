#include "swarmsight/execution/validity_checks.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_world.hpp"

namespace swarmsight::execution {
namespace {
using namespace testing;

TEST(BlindTime, IsTwiceTheTurnOverOmegaPlusTheHold) {
  ExecutorParams p;
  EXPECT_NEAR(blind_time(0.0, kPi / 2, 1.5, p), 2.0 * (kPi / 2) / (kPi / 3) + 1.5, 1e-12);
  p.hold_counts_as_blind = false;
  EXPECT_NEAR(blind_time(0.0, kPi / 2, 1.5, p), 3.0, 1e-12);  // the paper's t_turn
}

TEST(BlindTime, UsesTheWrappedTurn) {
  ExecutorParams p;
  p.hold_counts_as_blind = false;
  EXPECT_NEAR(blind_time(170.0 * kPi / 180, -170.0 * kPi / 180, 0.0, p),
              2.0 * (20.0 * kPi / 180) / (kPi / 3), 1e-12);
}

double deg(double d) { return d * kPi / 180.0; }

TEST(RemainingBlindTime, WithoutAForwardViewIsThePapersTurnPlusHold) {
  ExecutorParams p;  // forward_view_half_angle = 0
  EXPECT_NEAR(remaining_blind_time(0.0, 0.0, kPi / 2, 1.5, p), blind_time(0.0, kPi / 2, 1.5, p), 1e-12);
  // Half-way through the turn: the rest of it and the way back.
  EXPECT_NEAR(remaining_blind_time(kPi / 4, 0.0, kPi / 2, 1.5, p), (kPi / 4 + kPi / 2) / (kPi / 3) + 1.5, 1e-12);
}

TEST(RemainingBlindTime, OnlyTheYawBeyondTheForwardViewIsBlind) {
  ExecutorParams p;
  p.forward_view_half_angle = deg(30);
  // 70° turn: 40° blind there, 40° back, plus the hold (the target is outside the view).
  EXPECT_NEAR(remaining_blind_time(0.0, 0.0, deg(70), 1.5, p), 2.0 * deg(40) / p.omega + 1.5, 1e-12);
  // The same to the right.
  EXPECT_NEAR(remaining_blind_time(0.0, 0.0, deg(-70), 1.5, p), 2.0 * deg(40) / p.omega + 1.5, 1e-12);
  // A turn that stays within the view is not blind at all, hold included.
  EXPECT_NEAR(remaining_blind_time(0.0, 0.0, deg(25), 1.5, p), 0.0, 1e-12);
  // Already 50° turned (returning from an earlier task) toward 70°: 20° + 40° back.
  EXPECT_NEAR(remaining_blind_time(deg(50), 0.0, deg(70), 1.5, p), deg(60) / p.omega + 1.5, 1e-12);
  // Holding at 70° (the turn done): the way back and what is left of the hold.
  EXPECT_NEAR(remaining_blind_time(deg(70), 0.0, deg(70), 0.5, p), deg(40) / p.omega + 0.5, 1e-12);
  p.hold_counts_as_blind = false;
  EXPECT_NEAR(remaining_blind_time(0.0, 0.0, deg(70), 1.5, p), 2.0 * deg(40) / p.omega, 1e-12);
}

TEST(RemainingBlindTime, CrossingTheFlightHeadingSeesTheViewOnTheWay) {
  ExecutorParams p;
  p.forward_view_half_angle = deg(30);
  // From −50° (an earlier task's return) to +70°: the sweep crosses [−30°, 30°]
  // (60° seen) so 20° + 40° of it are blind, then 40° back.
  EXPECT_NEAR(remaining_blind_time(deg(-50), 0.0, deg(70), 0.0, p), deg(100) / p.omega, 1e-12);
}

TEST(RemainingBlindTime, WrapsAroundPi) {
  ExecutorParams p;
  p.forward_view_half_angle = deg(30);
  // Flight heading 170°, turn to −120° (= 240°, 70° to the left across ±180°).
  EXPECT_NEAR(remaining_blind_time(deg(170), deg(170), deg(-120), 0.0, p), 2.0 * deg(40) / p.omega, 1e-12);
}

TEST(TimeOutOfKnownMap, IsWhenTheTrajectoryNearsTheEndOfKnownSpace) {
  const auto map = corridor(10.0);
  // Samples are checked with a one-voxel neighbourhood: the first sample whose
  // neighbour voxel lies beyond x = 10 is in the voxel [9.8, 10.0).
  const double t_out = time_out_of_known_map(0.0, flying_state(0.0), straight(0.0, 15.0), map, {});
  EXPECT_GE(t_out, 9.8 - 1e-6);
  EXPECT_LT(t_out, 10.0);
}

TEST(TimeOutOfKnownMap, IsWhenTheTrajectoryNearsAnObstacle) {
  auto map = corridor(10.0);
  map.set_box({5.0, -1.0, 0.0}, {5.4, 1.0, 3.0}, true);
  const double t_out = time_out_of_known_map(0.0, flying_state(0.0), straight(0.0, 15.0), map, {});
  EXPECT_GE(t_out, 4.8 - 1e-6);
  EXPECT_LT(t_out, 5.0);
}

TEST(TimeOutOfKnownMap, StoppingInsideKnownSpaceNeverLeavesIt) {
  const auto map = corridor(10.0);
  Trajectory tr = straight(0.0, 3.0);
  tr.push_back({3.5, {3.2, 0.0, 1.5}, {0.0, 0.0, 0.0}});
  EXPECT_TRUE(std::isinf(time_out_of_known_map(0.0, flying_state(0.0), tr, map, {})));
}

TEST(TimeOutOfKnownMap, TrajectoryEndingAtSpeedEndsTheKnownHorizon) {
  const auto map = corridor(10.0);
  EXPECT_NEAR(time_out_of_known_map(0.0, flying_state(0.0), straight(0.0, 3.0), map, {}), 3.0, 1e-9);
}

TEST(TimeOutOfKnownMap, DroneOutsideKnownSpaceIsOutNow) {
  const auto map = corridor(10.0);
  auto s = flying_state(0.0);
  s.p_W.y() = 5.0;
  EXPECT_EQ(time_out_of_known_map(2.0, s, straight(2.0, 3.0), map, {}), 2.0);
}

TEST(CheckSafety, AcceptsWhenTheDroneCanStillBrakeInsideTheKnownMap) {
  const auto map = corridor(10.0);
  const auto r = check_safety(0.0, 3.0, flying_state(0.0), straight(0.0, 15.0), map, {});
  EXPECT_TRUE(r.ok);
  EXPECT_NEAR(r.v_after, 1.0, 1e-12);
  EXPECT_GE(r.t_out - 0.0 - 3.0, 1.0);
}

TEST(CheckSafety, RejectsWhenTheKnownMapEndsTooSoon) {
  // Known to x = 3: t_out in [2.8, 3) s, a_max·(t_out − 2.5) < 0.5 m/s < 1 m/s.
  const auto map = corridor(3.0);
  const auto r = check_safety(0.0, 2.5, flying_state(0.0), straight(0.0, 15.0), map, {});
  EXPECT_FALSE(r.ok);
  EXPECT_GE(r.t_out, 2.8 - 1e-6);
  EXPECT_LT(r.t_out, 3.0);
}

TEST(CheckSafety, AcceptsTheSameTurnWhenFlyingSlowly) {
  const auto map = corridor(3.0);
  const auto r = check_safety(0.0, 2.5, flying_state(0.0, 0.2), straight(0.0, 15.0, 0.2), map, {});
  EXPECT_TRUE(r.ok);
}

TEST(CheckSafety, NonIncreasingSampleTimesAreBadData) {
  const auto map = corridor(10.0);
  Trajectory tr = straight(0.0, 2.0);
  std::swap(tr[5], tr[6]);
  const auto r = check_safety(0.0, 1.0, flying_state(0.0), tr, map, {});
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.bad_trajectory);
}

TEST(CheckSafety, NaNSampleIsBadData) {
  const auto map = corridor(10.0);
  Trajectory tr = straight(0.0, 2.0);
  tr[3].p_W.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(check_safety(0.0, 1.0, flying_state(0.0), tr, map, {}).bad_trajectory);
}

TEST(CheckVisibility, TargetInKnownFreeSpaceIsVisible) {
  const auto map = corridor(10.0);
  const auto r = check_visibility({0, 0, 1.5}, {3.0, 0.5, 1.5}, map, {});
  EXPECT_TRUE(r.ok());
  EXPECT_NEAR(r.range, std::hypot(3.0, 0.5), 1e-12);
}

TEST(CheckVisibility, WallOfVoxelsHidesTheTarget) {
  auto map = corridor(10.0);
  map.set_box({1.6, -3.0, 0.0}, {1.8, 3.0, 3.0}, true);
  EXPECT_EQ(check_visibility({0, 0, 1.5}, {3.0, 0.5, 1.5}, map, {}).verdict,
            VisibilityVerdict::kBlocked);
}

TEST(CheckVisibility, TargetBeyondMaxRangeIsNotVisible) {
  const auto map = corridor(10.0);
  EXPECT_EQ(check_visibility({0, 0, 1.5}, {4.5, 0.0, 1.5}, map, {}).verdict,
            VisibilityVerdict::kOutOfRange);
}

TEST(CheckVisibility, UnknownSpaceDoesNotHideTheTarget) {
  mapping::KnownMap empty;
  EXPECT_TRUE(check_visibility({0, 0, 1.5}, {3.0, 0.0, 1.5}, empty, {}).ok());
}

TEST(CheckVisibility, OccupiedVoxelAtTheTargetItselfDoesNotCount) {
  // A drone mapped by mistake (or an obstacle touching it) at the target.
  auto map = corridor(10.0);
  map.set_box({2.8, -0.2, 1.4}, {3.2, 0.2, 1.6}, true);
  EXPECT_TRUE(check_visibility({0, 0, 1.5}, {3.0, 0.0, 1.5}, map, {}).ok());
}

TEST(ConstantVelocityTrajectory, HoldsTheVelocityOverTheHorizon) {
  const auto sut = constant_velocity_trajectory(flying_state(2.0), 2.0, 1.0, 0.25);
  ASSERT_EQ(sut.size(), 4u);
  EXPECT_DOUBLE_EQ(sut.front().t, 2.25);
  EXPECT_DOUBLE_EQ(sut.back().t, 3.0);
  EXPECT_TRUE(sut.back().p_W.isApprox(Eigen::Vector3d(3.0, 0.0, 1.5)));
}

TEST(ConstantVelocityTrajectory, GivesTheSameSafetyVerdictAsTheStraightPlan) {
  const auto map = corridor(3.0);
  const auto s = flying_state(0.0);
  EXPECT_FALSE(check_safety(0.0, 2.5, s, constant_velocity_trajectory(s, 0.0, 10.0, 0.1), map, {}).ok);
}

TEST(CameraPosition, RotatesTheBodyOffsetByYaw) {
  ExecutorParams p;
  p.camera_offset_B = {0.1, 0.0, 0.05};
  DroneState s;
  s.p_W = {1, 2, 3};
  s.yaw = kPi / 2;
  EXPECT_TRUE(camera_position(s, p).isApprox(Eigen::Vector3d(1.0, 2.1, 3.05)));
}

}  // namespace
}  // namespace swarmsight::execution
