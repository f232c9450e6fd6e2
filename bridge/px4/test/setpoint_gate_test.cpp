#include "swarmsight/px4/setpoint_gate.hpp"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::px4 {
namespace {

constexpr std::uint8_t kOffboard = 14, kPosctl = 2;

Setpoint user(float yaw = 0.25f) {
  Setpoint s;
  s.timestamp_us = 123;
  s.position = {1.5f, -2.25f, -3.0f};
  s.velocity = {0.5f, NAN, 0.0f};
  s.yaw = yaw;
  return s;
}

bool same_bits(const Setpoint& a, const Setpoint& b) {
  return a.timestamp_us == b.timestamp_us && std::memcmp(&a.position, &b.position, sizeof a.position) == 0 &&
         std::memcmp(&a.velocity, &b.velocity, sizeof a.velocity) == 0 &&
         std::memcmp(&a.acceleration, &b.acceleration, sizeof a.acceleration) == 0 &&
         std::memcmp(&a.jerk, &b.jerk, sizeof a.jerk) == 0 && std::memcmp(&a.yaw, &b.yaw, sizeof a.yaw) == 0 &&
         std::memcmp(&a.yawspeed, &b.yawspeed, sizeof a.yawspeed) == 0;
}

class SetpointGateTest : public ::testing::Test {
 protected:
  SetpointGateParams p() {
    SetpointGateParams q;
    q.omega = 1.0;
    return q;
  }
  SetpointGate gate{p()};
};

TEST_F(SetpointGateTest, NothingGoesOutBeforeOffboard) {
  auto out = gate.on_user_setpoint(user(), std::nullopt, 1.0);
  EXPECT_FALSE(out.setpoint);
  EXPECT_STREQ(out.refusal, "not_offboard");  // no VehicleStatus yet
  gate.on_status(kPosctl, 1.0);
  out = gate.on_user_setpoint(user(), std::nullopt, 1.1);
  EXPECT_STREQ(out.refusal, "not_offboard");
  gate.on_status(kOffboard, 1.2);
  out = gate.on_user_setpoint(user(), std::nullopt, 1.3);
  ASSERT_TRUE(out.setpoint);
  // A status that stops counts as leaving offboard.
  out = gate.on_user_setpoint(user(), std::nullopt, 1.2 + 2.5);
  EXPECT_STREQ(out.refusal, "not_offboard");
}

TEST_F(SetpointGateTest, OutsideAnObservationTheUserSetpointPassesBitForBit) {
  gate.on_status(kOffboard, 0.0);
  const Setpoint in = user();
  const auto out = gate.on_user_setpoint(in, std::nullopt, 0.1);
  ASSERT_TRUE(out.setpoint);
  EXPECT_FALSE(out.merged);
  EXPECT_TRUE(same_bits(*out.setpoint, in));
}

TEST_F(SetpointGateTest, StaleUserSetpointIsNotForwarded) {
  gate.on_status(kOffboard, 10.0);
  const auto out = gate.on_user_setpoint(user(), 10.0 - 0.6, 10.0);  // stamped 0.6 s ago
  EXPECT_FALSE(out.setpoint);
  EXPECT_STREQ(out.refusal, "stale_setpoint");
  EXPECT_TRUE(gate.on_user_setpoint(user(), 10.0 - 0.4, 10.0).setpoint);
}

TEST_F(SetpointGateTest, ObservationYawIsMergedAtMostOmegaPerSecondAndKeepsThePosition) {
  gate.on_status(kOffboard, 0.0);
  gate.on_odometry(0.0, {0, 0, 0}, 0.0);  // the drone points north
  // ENU yaw π/2 (north) -> NED 0; ENU 0 (east) -> NED π/2.
  ASSERT_EQ(gate.on_yaw_command(0.0, 2.0, 7, 0.0, 0.0), nullptr);
  EXPECT_TRUE(gate.observing(0.0));
  float yaw = 0.0f;
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.05 * k;
    gate.on_status(kOffboard, t);
    const auto out = gate.on_user_setpoint(user(), std::nullopt, t);
    ASSERT_TRUE(out.setpoint);
    EXPECT_TRUE(out.merged);
    EXPECT_EQ(out.setpoint->position, user().position);                             // untouched, bit for bit
    EXPECT_LE(std::abs(out.setpoint->yaw - yaw), 1.0 * 0.05 + 1e-6) << "at " << t;  // ω = min(2, 1)
    yaw = out.setpoint->yaw;
    if (t < 1.5) EXPECT_FLOAT_EQ(out.setpoint->yawspeed, 1.0f);
  }
  EXPECT_FLOAT_EQ(yaw, static_cast<float>(kPi / 2));
  EXPECT_FLOAT_EQ(gate.on_user_setpoint(user(), std::nullopt, 2.05).setpoint->yawspeed, 0.0f);
}

TEST_F(SetpointGateTest, SlewTakesTheShortWayAcrossPi) {
  gate.on_status(kOffboard, 0.0);
  gate.on_odometry(3.0, {0, 0, 0}, 0.0);
  // Target NED −3.0 (ENU π/2 + 3.0): 0.28 rad the short way through π.
  ASSERT_EQ(gate.on_yaw_command(wrap_angle(kPi / 2 + 3.0), 1.0, 1, 0.0, 0.0), nullptr);
  const auto a = gate.on_user_setpoint(user(), std::nullopt, 0.0);
  const auto b = gate.on_user_setpoint(user(), std::nullopt, 0.1);
  EXPECT_NEAR(b.setpoint->yaw, 3.1, 1e-6);
  EXPECT_GT(b.setpoint->yawspeed, 0.0f);  // increasing through π
  (void)a;
}

TEST_F(SetpointGateTest, YawCommandsAreCheckedAndExpire) {
  gate.on_status(kOffboard, 0.0);
  EXPECT_STREQ(gate.on_yaw_command(NAN, 1.0, 1, 0.0, 0.0), "invalid_yaw_command");
  EXPECT_STREQ(gate.on_yaw_command(0.0, 1.0, 1, 0.0, 3.5), "stale_yaw_command");  // 3.5 s old, lifespan 3 s
  ASSERT_EQ(gate.on_yaw_command(0.0, 1.0, 1, 1.0, 1.0), nullptr);
  EXPECT_STREQ(gate.on_yaw_command(0.5, 1.0, 1, 0.9, 1.1), "stale_yaw_command");  // overtaken by a newer one
  gate.on_status(kOffboard, 3.9);
  EXPECT_TRUE(gate.on_user_setpoint(user(), std::nullopt, 3.9).merged);
  gate.on_status(kOffboard, 4.1);
  const Setpoint in = user();
  const auto out = gate.on_user_setpoint(in, std::nullopt, 4.1);  // the command is 3.1 s old
  ASSERT_TRUE(out.setpoint);
  EXPECT_FALSE(out.merged);
  EXPECT_TRUE(same_bits(*out.setpoint, in));
  EXPECT_STREQ(gate.take_event(), "yaw_command_expired");
  EXPECT_EQ(gate.take_event(), nullptr);
}

TEST_F(SetpointGateTest, TaskZeroEndsTheObservation) {
  gate.on_status(kOffboard, 0.0);
  ASSERT_EQ(gate.on_yaw_command(0.0, 1.0, 5, 0.0, 0.0), nullptr);
  ASSERT_EQ(gate.on_yaw_command(0.0, 1.0, 0, 0.1, 0.1), nullptr);
  EXPECT_FALSE(gate.on_user_setpoint(user(), std::nullopt, 0.2).merged);
}

TEST(SetpointGateHold, HoldsThePositionWithoutUserSetpointsOnlyInOffboard) {
  SetpointGateParams q;
  q.hold = true;
  SetpointGate gate(q);
  EXPECT_STREQ(gate.on_hold_tick(0.0, 1).refusal, "no_odometry");
  gate.on_odometry(0.5, {4.0f, 5.0f, -2.0f}, 0.0);
  EXPECT_STREQ(gate.on_hold_tick(0.1, 2).refusal, "not_offboard");
  gate.on_status(kOffboard, 0.2);
  auto out = gate.on_hold_tick(0.2, 3);
  ASSERT_TRUE(out.setpoint);
  EXPECT_EQ(out.setpoint->position, (std::array<float, 3>{4.0f, 5.0f, -2.0f}));
  EXPECT_FLOAT_EQ(out.setpoint->yaw, 0.5f);
  EXPECT_EQ(out.setpoint->timestamp_us, 3u);
  gate.on_odometry(0.5, {4.5f, 5.0f, -2.0f}, 0.3);  // drifting: the hold point stays
  EXPECT_EQ(gate.on_hold_tick(0.3, 4).setpoint->position[0], 4.0f);
  // A user stream takes over; hold is silent while it is fresh.
  ASSERT_TRUE(gate.on_user_setpoint(user(), std::nullopt, 0.4).setpoint);
  EXPECT_FALSE(gate.on_hold_tick(0.5, 5).setpoint);
  EXPECT_EQ(gate.on_hold_tick(0.5, 5).refusal, nullptr);
}

}  // namespace
}  // namespace swarmsight::px4
