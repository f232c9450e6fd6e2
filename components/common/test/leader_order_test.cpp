#include "swarmsight/common/leader_order.hpp"

#include <gtest/gtest.h>

namespace swarmsight {
namespace {

TEST(LeaderOrder, TermFirstThenSeqWithinOneLeader) {
  EXPECT_EQ(order_leader_message({2, 5, 1}, {1, 0, 99}, std::nullopt), LeaderOrder::kNewer);
  EXPECT_EQ(order_leader_message({1, 0, 99}, {2, 5, 1}, 0u), LeaderOrder::kOlderTerm)
      << "even from the followed leader";
  EXPECT_EQ(order_leader_message({1, 0, 4}, {1, 0, 3}, std::nullopt), LeaderOrder::kNewer);
  EXPECT_EQ(order_leader_message({1, 0, 3}, {1, 0, 3}, std::nullopt), LeaderOrder::kOlderSeq);
  EXPECT_EQ(order_leader_message({1, 0, 2}, {1, 0, 3}, 0u), LeaderOrder::kOlderSeq);
}

// Two leaders of one term (each elected itself before it saw the other).
TEST(LeaderOrder, BetweenTwoLeadersOfOneTermTheFollowedOneWinsElseTheLowerId) {
  EXPECT_EQ(order_leader_message({1, 0, 1}, {1, 2, 40}, 0u), LeaderOrder::kNewer);
  EXPECT_EQ(order_leader_message({1, 2, 41}, {1, 0, 1}, 0u), LeaderOrder::kLosingLeader);
  EXPECT_EQ(order_leader_message({1, 2, 41}, {1, 0, 1}, 2u), LeaderOrder::kNewer) << "the election follows drone_2";
  EXPECT_EQ(order_leader_message({1, 0, 1}, {1, 2, 40}, std::nullopt), LeaderOrder::kNewer);
  EXPECT_EQ(order_leader_message({1, 2, 41}, {1, 0, 1}, std::nullopt), LeaderOrder::kLosingLeader);
  EXPECT_EQ(order_leader_message({1, 2, 41}, {1, 0, 1}, 7u), LeaderOrder::kLosingLeader) << "neither is followed";
}

}  // namespace
}  // namespace swarmsight
