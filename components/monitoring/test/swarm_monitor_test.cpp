#include "swarmsight/monitoring/swarm_monitor.hpp"

#include <gtest/gtest.h>

namespace swarmsight::monitoring {
namespace {

TEST(SwarmMonitor, CountsSequenceGapsAsLost) {
  SwarmMonitor sut({}, 1.0, 1.0);
  for (uint64_t seq : {1, 2, 5, 6}) sut.on_state(3, seq, 10.0, true, 10.0);
  EXPECT_EQ(sut.peers().at(3).received, 4u);
  EXPECT_EQ(sut.peers().at(3).lost, 2u);
}

TEST(SwarmMonitor, LateArrivalIsReorderedNotLost) {
  SwarmMonitor sut({}, 1.0, 1.0);
  sut.on_state(3, 1, 10.0, true, 10.0);
  sut.on_state(3, 3, 10.0, true, 10.0);
  EXPECT_EQ(sut.on_state(3, 2, 10.0, true, 10.0), StateVerdict::kReordered);
  EXPECT_EQ(sut.peers().at(3).lost, 0u);
  EXPECT_EQ(sut.peers().at(3).reordered, 1u);
}

TEST(SwarmMonitor, RejectsInvalidStaleAndUnexpected) {
  SwarmMonitor sut({1, 2}, 1.0, 0.5);
  EXPECT_EQ(sut.on_state(1, 1, 10.0, false, 10.0), StateVerdict::kInvalid);
  EXPECT_EQ(sut.on_state(1, 1, 9.0, true, 10.0), StateVerdict::kStale);
  EXPECT_EQ(sut.on_state(7, 1, 10.0, true, 10.0), StateVerdict::kUnexpected);
  EXPECT_TRUE(sut.peers().empty());
}

TEST(SwarmMonitor, SilentPeerIsLostOnceAndRejoins) {
  SwarmMonitor sut({}, 1.0, 5.0);
  sut.on_state(2, 1, 0.0, true, 0.0);
  EXPECT_TRUE(sut.check_liveness(0.5).empty());
  EXPECT_EQ(sut.check_liveness(1.6), std::vector<uint32_t>{2});
  EXPECT_TRUE(sut.check_liveness(2.0).empty());  // reported once
  sut.on_state(2, 2, 3.0, true, 3.0);
  EXPECT_TRUE(sut.peers().at(2).alive);
  EXPECT_EQ(sut.peers().at(2).rejoins, 1u);
}

TEST(SwarmMonitor, RestartCountsFromOneAgain) {
  SwarmMonitor sut({}, 1.0, 5.0);
  for (uint64_t s = 1; s <= 10; ++s) sut.on_state(2, s, 0.1 * s, true, 0.1 * s);
  EXPECT_EQ(sut.on_state(2, 1, 2.0, true, 2.0), StateVerdict::kOk);
  EXPECT_EQ(sut.peers().at(2).restarts, 1u);
  EXPECT_EQ(sut.peers().at(2).lost, 0u);
}

TEST(SwarmMonitor, SummaryNamesMissingDrones) {
  SwarmMonitor sut({1, 2}, 1.0, 5.0);
  sut.on_state(1, 1, 0.0, true, 0.0);
  EXPECT_NE(sut.summary(0.0).find("never heard: drone_2"), std::string::npos);
}

}  // namespace
}  // namespace swarmsight::monitoring
