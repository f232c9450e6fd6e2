// StatusThrottle: news goes out at the next look, the rest once per heartbeat.
#include "swarmsight/runtime/status_throttle.hpp"

#include <gtest/gtest.h>

namespace swarmsight::runtime {
namespace {

using Counters = StatusThrottle::Counters;

// Looks every 1 s, as a container with status_period_s = 1 does.
struct Looks {
  StatusThrottle throttle{5.0};
  double t = 0.0;
  bool look(bool active, const Counters& c) {
    const bool sent = throttle.should_send("comp", t, active, c);
    t += 1.0;
    return sent;
  }
};

TEST(StatusThrottle, WithoutHeartbeatEveryLookSends) {
  StatusThrottle th(0.0);
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(th.should_send("c", i, true, {{"n", 7}}));
  EXPECT_EQ(th.sent(), 10u);
  EXPECT_EQ(th.withheld(), 0u);
}

TEST(StatusThrottle, UnchangedStatusGoesOutOncePerHeartbeat) {
  Looks l;
  std::vector<bool> sent;
  for (int i = 0; i < 12; ++i) sent.push_back(l.look(true, {{"matched_writers:/swarm/states", 4}}));
  // First look, then at t = 5 s and 10 s.
  const std::vector<bool> want = {true, false, false, false, false, true, false, false, false, false, true, false};
  EXPECT_EQ(sent, want);
  EXPECT_EQ(l.throttle.sent(), 3u);
  EXPECT_EQ(l.throttle.withheld(), 9u);
}

TEST(StatusThrottle, ALevelChangeIsNewsAtOnceAndItsEndToo) {
  Looks l;
  EXPECT_TRUE(l.look(true, {{"leader_id", 0}, {"term", 0}}));
  EXPECT_FALSE(l.look(true, {{"leader_id", 0}, {"term", 0}}));
  // A new leader (not from zero, not a decrease: the case a "from zero" rule would miss).
  EXPECT_TRUE(l.look(true, {{"leader_id", 2}, {"term", 3}}));
  EXPECT_TRUE(l.look(true, {{"leader_id", 2}, {"term", 3}}));  // stopped changing: confirms the new value
  EXPECT_FALSE(l.look(true, {{"leader_id", 2}, {"term", 3}}));
}

TEST(StatusThrottle, ATallyIsNewsWhenItStartsAndWhenItStops) {
  Looks l;
  EXPECT_TRUE(l.look(true, {{"drifts_accepted", 0}}));
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 0}}));
  EXPECT_TRUE(l.look(true, {{"drifts_accepted", 3}}));  // t = 2: the first estimate accepted
  // Growing steadily: only the heartbeat (5 s after t = 2).
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 13}}));
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 23}}));
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 33}}));
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 43}}));
  EXPECT_TRUE(l.look(true, {{"drifts_accepted", 53}}));  // t = 7: heartbeat
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 63}}));
  // No estimate any more (the leader is gone): news at the first look without one.
  EXPECT_TRUE(l.look(true, {{"drifts_accepted", 63}}));
  EXPECT_FALSE(l.look(true, {{"drifts_accepted", 63}}));
}

TEST(StatusThrottle, ActivityAndCounterNamesAreNews) {
  Looks l;
  EXPECT_TRUE(l.look(false, {{"a", 1}}));
  EXPECT_FALSE(l.look(false, {{"a", 1}}));
  EXPECT_TRUE(l.look(true, {{"a", 1}}));  // became active (leader)
  EXPECT_FALSE(l.look(true, {{"a", 1}}));
  EXPECT_TRUE(l.look(true, {{"a", 1}, {"drop.gate", 1}}));  // a new drop reason
  EXPECT_FALSE(l.look(true, {{"a", 1}, {"drop.gate", 1}}));
  EXPECT_TRUE(l.look(true, {{"drop.gate", 1}, {"a", 1}}));  // same set, other order: another layout
}

TEST(StatusThrottle, NeverCostsMoreThanOneStatusPerLook) {
  // A counter that changes every other look is news at every look; that is the bound.
  Looks l;
  int sent = 0;
  for (uint64_t i = 0; i < 20; ++i) sent += l.look(true, {{"x", i / 2}});
  EXPECT_LE(sent, 20);
  EXPECT_GE(sent, 18);
}

TEST(StatusThrottle, ComponentsAreThrottledSeparately) {
  StatusThrottle th(5.0);
  EXPECT_TRUE(th.should_send("a", 0.0, true, {{"n", 1}}));
  EXPECT_TRUE(th.should_send("b", 0.0, true, {{"n", 1}}));
  EXPECT_FALSE(th.should_send("a", 1.0, true, {{"n", 1}}));
  EXPECT_TRUE(th.should_send("b", 1.0, false, {{"n", 1}}));
}

TEST(StatusThrottle, AClockThatWentBackDoesNotSilenceAComponent) {
  StatusThrottle th(5.0);
  EXPECT_TRUE(th.should_send("a", 100.0, true, {{"n", 1}}));
  EXPECT_FALSE(th.should_send("a", 101.0, true, {{"n", 1}}));
  EXPECT_TRUE(th.should_send("a", 3.0, true, {{"n", 1}}));  // simulation restarted at 0
  EXPECT_FALSE(th.should_send("a", 4.0, true, {{"n", 1}}));
  EXPECT_TRUE(th.should_send("a", 8.0, true, {{"n", 1}}));
}

}  // namespace
}  // namespace swarmsight::runtime
