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

// A simulated clock that starts at 2.6 s (the simulator ran before this
// drone's /clock reader matched) has not given 2.6 s of discovery: the grace
// runs from the first time the clock gives, not from 0.
TEST(Election, WithoutAStartTimeTheGraceRunsFromStartGraceNotFromZero) {
  Election sut(3, true, NAN, 1.0);
  EXPECT_FALSE(sut.evaluate(0.0).is_leader);  // before the clock: may follow, never takes over
  sut.start_grace(2.6);
  EXPECT_FALSE(sut.evaluate(2.6).is_leader);
  sut.peer_up("a", {1, true});
  sut.on_announcement(1, 1, 2.7);
  auto d = sut.evaluate(2.7);
  EXPECT_FALSE(d.is_leader);
  EXPECT_EQ(d.leader_id, std::optional<uint32_t>(1));
  // Alone, it takes over once the grace has run from 2.6 s.
  Election alone(3, true, NAN, 1.0);
  alone.start_grace(2.6);
  alone.start_grace(3.0);  // the first call counts
  EXPECT_FALSE(alone.evaluate(3.5).is_leader);
  d = alone.evaluate(3.6);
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

// docs/security.md, "A forged leader term": each election adds one, so a
// term far ahead of the highest accepted one is refused; it cannot capture
// the followers nor make the next term (max + 1) wrap to 0.
TEST(Election, AForgedTermOf2To63IsRefusedAndTheHonestLeaderKeepsItsFollowers) {
  Election sut(2, true, 0.0, 1.0);
  sut.peer_up("a", {1, true});
  ASSERT_TRUE(sut.on_announcement(1, 1, 0.5));
  EXPECT_FALSE(sut.on_announcement(1, uint64_t{1} << 63, 0.6));
  EXPECT_FALSE(sut.on_announcement(1, ~uint64_t{0}, 0.7));
  EXPECT_EQ(sut.terms_refused(), 2u);
  const auto d = sut.evaluate(2.0);
  EXPECT_EQ(*d.leader_id, 1u);
  EXPECT_EQ(d.term, 1u);
  EXPECT_EQ(sut.max_term_seen(), 1u);
  // The leader goes: the next term is 2, not a wrapped 0.
  sut.peer_down("a");
  EXPECT_EQ(sut.evaluate(3.0).term, 2u);
}

TEST(Election, ATermMayGrowByOnePerElectionIntervalSoAHealedPartitionIsFollowed) {
  // The other side of a 60 s partition elected once per second at most:
  // 60 terms ahead after 60 s is allowed, 60 ahead after 10 s is not.
  Election sut(2, true, 0.0, 1.0, TermBoundParams{16.0, 1.0});
  sut.peer_up("a", {1, true});
  ASSERT_TRUE(sut.on_announcement(1, 3, 1.0));
  EXPECT_FALSE(sut.on_announcement(1, 63, 11.0));
  EXPECT_TRUE(sut.on_announcement(1, 63, 61.0));
  EXPECT_EQ(sut.evaluate(62.0).term, 63u);
  // A drone joining a swarm that already had a few failovers follows it at once.
  Election joiner(5, true, 100.0, 1.0);
  joiner.peer_up("a", {1, true});
  EXPECT_TRUE(joiner.on_announcement(1, 12, 100.1));
}

TEST(TermBound, LimitGrowsWithTimeAndNeverReachesTheWrap) {
  TermBound b({16.0, 2.0}, 0.0);
  EXPECT_EQ(b.limit(0.0), 16u);
  EXPECT_EQ(b.limit(20.0), 26u);
  EXPECT_TRUE(b.admit(10, 1.0));
  EXPECT_EQ(b.limit(1.0), 26u);
  EXPECT_FALSE(b.admit(27, 1.0));
  EXPECT_EQ(b.accepted(), 10u);
  EXPECT_LE(TermBound({1e6, 1e-9}).limit(1e300), TermBound::kMaxTerm);
  EXPECT_EQ(TermBound({16.0, 0.0}).limit(0.0), TermBound::kMaxTerm);  // 0 disables
}

}  // namespace
}  // namespace swarmsight::election
