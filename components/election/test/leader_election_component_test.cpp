// Leader election between real container processes: one leader, failover
// after kill -9 within 3 s with a higher term, a restarted follower rejoins
// without changing the leader.
#include <signal.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "test_support.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using Leader = swarmsight_msgs::msg::LeaderState;

class LeaderElectionComponent : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::unique_domain();
    dir_ = testing::temp_dir("election");
    std::ofstream(dir_ + "/c.yaml") << "container: {leader: election}\n"
                                       "components:\n  - component: leader_election\n";
  }
  void TearDown() override {
    group_.stop_all(3s);
    runtime::clean_stale_shm();
  }
  size_t start(uint32_t id) {
    return group_.spawn("drone_" + std::to_string(id),
                        {testing::swarmsight_binary(), "container", "--drone-id", std::to_string(id), "--config",
                         dir_ + "/c.yaml"},
                        {}, dir_ + "/drone_" + std::to_string(id) + "_" + std::to_string(group_.children().size()) + ".log");
  }
  static bool has(const std::vector<Leader>& v, uint32_t leader, uint64_t min_term = 0) {
    for (const auto& m : v)
      if (m.leader_id() == leader && m.term() >= min_term) return true;
    return false;
  }
  std::string dir_;
  runtime::ProcessGroup group_;
};

TEST_F(LeaderElectionComponent, OneLeaderThenFailoverWithinThreeSecondsAfterKill9) {
  const size_t d1 = start(1);
  start(2);
  start(3);
  testing::TestParticipant tp;
  testing::Probe<Leader> leader(tp, runtime::topics::kLeader, runtime::QosPreset::kReliableState);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return has(v, 1); }, 20s));
  // Exactly one leader: within a second of election nobody else announces.
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return v.size() >= 3; }, 5s));
  uint64_t term = 0;
  for (const auto& m : leader.samples()) {
    EXPECT_EQ(m.leader_id(), 1u);
    term = std::max<uint64_t>(term, m.term());
  }
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return !v.empty() && v.back().members().size() == 3; }, 10s));

  const auto t_kill = std::chrono::steady_clock::now();
  group_.signal(d1, SIGKILL);
  ASSERT_TRUE(leader.wait_for([&](const auto& v) { return has(v, 2, term + 1); }, 10s)) << "no failover";
  const double failover_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  std::printf("failover after kill -9: %.2f s\n", failover_s);
  EXPECT_LT(failover_s, 3.0);
  EXPECT_FALSE(has(leader.samples(), 3, term + 1)) << "two new leaders";
}

TEST_F(LeaderElectionComponent, RestartedFollowerRejoinsWithoutChangingTheLeader) {
  start(1);
  const size_t d2 = start(2);
  testing::TestParticipant tp;
  testing::Probe<Leader> leader(tp, runtime::topics::kLeader, runtime::QosPreset::kReliableState);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return has(v, 1); }, 20s));
  const uint64_t term = leader.samples().back().term();
  group_.signal(d2, SIGKILL);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return !v.empty() && v.back().members().size() == 1; }, 10s))
      << "leader did not notice the follower's death";
  start(2);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return !v.empty() && v.back().members().size() == 2; }, 10s));
  for (const auto& m : leader.samples()) {
    EXPECT_EQ(m.leader_id(), 1u);
    EXPECT_EQ(m.term(), term) << "a rejoining follower must not change the term";
  }
}

TEST_F(LeaderElectionComponent, RestartedLowerIdDoesNotTakeOverFromTheIncumbent) {
  const size_t d1 = start(1);
  start(2);
  testing::TestParticipant tp;
  testing::Probe<Leader> leader(tp, runtime::topics::kLeader, runtime::QosPreset::kReliableState);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return has(v, 1); }, 20s));
  group_.signal(d1, SIGKILL);
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return has(v, 2); }, 10s));
  // Only what is announced after the restart counts. Drone 1's announcements
  // from before the kill are in the probe's history too, and drone 2 may take
  // over with the same term 1: when drone 1 is killed right after its first
  // announcement, drone 2 can lose its lease without ever having heard that
  // term (seen under load), so a term bound would match those old samples.
  const size_t before_restart = leader.samples().size();
  const auto announced_by_1_since_restart = [&](const std::vector<Leader>& v) {
    for (size_t i = before_restart; i < v.size(); ++i)
      if (v[i].leader_id() == 1u) return true;
    return false;
  };
  start(1);  // drone 1 comes back
  ASSERT_TRUE(leader.wait_for([](const auto& v) { return !v.empty() && v.back().members().size() == 2; }, 10s));
  // An observation window longer than drone 1's start-up grace plus a few
  // announcement periods: it must not announce itself as leader in it.
  EXPECT_FALSE(leader.wait_for(announced_by_1_since_restart, 2500ms));
  EXPECT_EQ(leader.samples().back().leader_id(), 2u);
}

}  // namespace
}  // namespace swarmsight
