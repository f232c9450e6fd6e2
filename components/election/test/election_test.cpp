#include "swarmsight/election/election.hpp"

#include <gtest/gtest.h>

namespace swarmsight::election {
namespace {

TEST(Election, WaitsForTheStartupGraceBeforeTakingOver) {
  Election sut(1, true, 0.0, 1.0);
  EXPECT_FALSE(sut.evaluate(0.5).is_leader);
  const auto d = sut.evaluate(1.0);
  EXPECT_TRUE(d.is_leader);
  EXPECT_EQ(d.term, 1u);
}

TEST(Election, LowestLiveCandidateLeads) {
  Election two(2, true, 0.0, 1.0);
  two.peer_up("a", {1, true});
  two.peer_up("c", {3, true});
  EXPECT_FALSE(two.evaluate(2.0).is_leader);
  Election one(1, true, 0.0, 1.0);
  one.peer_up("b", {2, true});
  EXPECT_TRUE(one.evaluate(2.0).is_leader);
}

TEST(Election, DronesThatCannotLeadAreSkipped) {
  Election sut(2, true, 0.0, 1.0);
  sut.peer_up("a", {1, false});
  EXPECT_TRUE(sut.evaluate(2.0).is_leader);
  Election follower(5, false, 0.0, 0.0);
  EXPECT_FALSE(follower.evaluate(10.0).is_leader);
}

TEST(Election, FollowsAnAnnouncedLeader) {
  Election sut(2, true, 0.0, 1.0);
  sut.peer_up("a", {1, true});
  sut.on_announcement(1, 4);
  const auto d = sut.evaluate(2.0);
  EXPECT_FALSE(d.is_leader);
  EXPECT_EQ(*d.leader_id, 1u);
  EXPECT_EQ(d.term, 4u);
}

TEST(Election, TakesOverWithAHigherTermWhenTheLeaderDies) {
  Election sut(2, true, 0.0, 1.0);
  sut.peer_up("a", {1, true});
  sut.on_announcement(1, 4);
  sut.evaluate(2.0);
  sut.peer_down("a");
  const auto d = sut.evaluate(5.0);
  EXPECT_TRUE(d.is_leader);
  EXPECT_EQ(d.term, 5u);
}

TEST(Election, StickyLeaderIsKeptWhenALowerIdRejoins) {
  // Drone 1 restarted: it sees drone 2 leading and follows, it does not take over.
  Election restarted(1, true, 100.0, 1.0);
  restarted.peer_up("b", {2, true});
  restarted.on_announcement(2, 7);
  const auto d = restarted.evaluate(102.0);
  EXPECT_FALSE(d.is_leader);
  EXPECT_EQ(*d.leader_id, 2u);
  // And the leader keeps leading.
  Election leader(2, true, 0.0, 1.0);
  leader.on_announcement(1, 3);  // stale: drone 1 is not alive
  leader.evaluate(2.0);
  ASSERT_TRUE(leader.current().is_leader);
  leader.peer_up("a", {1, true});
  EXPECT_TRUE(leader.evaluate(3.0).is_leader);
}

TEST(Election, AfterAPartitionTheHigherTermSurvives) {
  Election sut(1, true, 0.0, 0.0);
  sut.evaluate(0.0);  // leader, term 1
  ASSERT_TRUE(sut.current().is_leader);
  sut.peer_up("c", {3, true});
  sut.on_announcement(3, 2);  // the other side elected drone 3 with term 2
  const auto d = sut.evaluate(1.0);
  EXPECT_FALSE(d.is_leader);
  EXPECT_EQ(*d.leader_id, 3u);
}

TEST(Election, EqualTermsLowerIdSurvives) {
  Election three(3, true, 0.0, 0.0);
  three.evaluate(0.0);  // term 1
  three.peer_up("a", {1, true});
  three.on_announcement(1, 1);
  EXPECT_FALSE(three.evaluate(1.0).is_leader);
  Election one(1, true, 0.0, 0.0);
  one.evaluate(0.0);
  one.peer_up("c", {3, true});
  one.on_announcement(3, 1);
  EXPECT_TRUE(one.evaluate(1.0).is_leader);
}

TEST(Election, TermsOnlyGrow) {
  Election sut(1, true, 0.0, 0.0);
  sut.on_announcement(9, 10);  // heard once, but drone 9 is not (or no longer) alive
  const auto d = sut.evaluate(0.0);
  EXPECT_TRUE(d.is_leader);
  EXPECT_EQ(d.term, 11u);
}

}  // namespace
}  // namespace swarmsight::election
