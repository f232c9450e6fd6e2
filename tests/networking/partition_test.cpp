// A real network partition and its healing, in network namespaces this test
// creates (it needs root; skipped otherwise):
//
//   netns A (10.199.0.1): drones 1, 2 + world A (their states and detections)
//   netns B (10.199.0.2): drones 3, 4 + world B
//   netns H: bridge 10.199.0.3 joining A and B by veth pairs; the test's
//            observer lives here and hears both sides all the time
//
// The split is an nftables rule in A dropping every packet to/from B; healing
// deletes it. Nothing leaves these namespaces (no host interface is touched).
//
// Expected, by the rule in election.hpp: before the split one leader (drone 1,
// term T). During it, A keeps drone 1 (term T), B loses it after the 2 s lease
// and elects drone 3 with term T+1, which resumes from drone 1's last snapshot.
// Both fuse their own pair's detections. After healing the higher term stays:
// drone 1 steps down, drone 3 survives with its own filter (its estimates
// continue without a jump, nothing of drone 1's is adopted), and soon there is
// exactly one leader with all four members.
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>

#include "swarm_fixture.hpp"

namespace swarmsight::testing::net {
namespace {

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

bool enter_netns(const std::string& ns) {
  const int fd = open(("/var/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = setns(fd, CLONE_NEWNET) == 0;
  close(fd);
  return ok;
}

/// Runs fn on a thread inside `ns`: DDS participants created there keep
/// their sockets and threads in that namespace.
template <class F>
void in_netns(const std::string& ns, F fn) {
  std::thread t([&] {
    if (enter_netns(ns)) fn();
  });
  t.join();
}

class Partition : public SwarmTest {
 protected:
  void SetUp() override {
    SwarmTest::SetUp();
    const std::string p = "ss" + std::to_string(getpid());
    a_ = p + "a", b_ = p + "b", h_ = p + "h";
    if (geteuid() != 0 || sh("ip netns add " + a_) != 0) GTEST_SKIP() << "needs root and ip netns";
    made_ = true;
    const std::vector<std::string> cmds = {
        "ip netns add " + b_, "ip netns add " + h_,
        "ip -n " + h_ + " link add br0 type bridge", "ip -n " + h_ + " addr add 10.199.0.3/24 dev br0",
        "ip -n " + h_ + " link set br0 up", "ip -n " + h_ + " link set lo up",
        // veth pairs created inside the namespaces (never on the host).
        "ip -n " + a_ + " link add va type veth peer name ha netns " + h_,
        "ip -n " + b_ + " link add vb type veth peer name hb netns " + h_,
        "ip -n " + a_ + " addr add 10.199.0.1/24 dev va", "ip -n " + b_ + " addr add 10.199.0.2/24 dev vb",
        "ip -n " + a_ + " link set va up", "ip -n " + b_ + " link set vb up",
        "ip -n " + a_ + " link set lo up", "ip -n " + b_ + " link set lo up",
        "ip -n " + h_ + " link set ha master br0", "ip -n " + h_ + " link set hb master br0",
        "ip -n " + h_ + " link set ha up", "ip -n " + h_ + " link set hb up"};
    for (const auto& c : cmds) ASSERT_EQ(sh(c), 0) << c;
    home_ = open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    // The test's own DDS participants live in H (this thread and those it starts).
    ASSERT_TRUE(enter_netns(h_));
  }
  void TearDown() override {
    if (world_a_) world_a_->stop();
    if (world_b_) world_b_->stop();
    world_a_.reset();
    world_b_.reset();
    tp_a_.reset();
    tp_b_.reset();
    SwarmTest::TearDown();
    if (home_ >= 0) {
      setns(home_, CLONE_NEWNET);
      close(home_);
    }
    if (made_)
      for (const auto& ns : {a_, b_, h_}) sh("ip netns del " + ns);
  }
  std::string dds(const std::string& self) const {
    return ", interfaces: [" + self + "], initial_peers: [10.199.0.1, 10.199.0.2, 10.199.0.3]";
  }
  size_t start_in(const std::string& ns, uint32_t id, const std::string& config) {
    index_[id] = group_.spawn("drone_" + std::to_string(id),
                              {"/usr/sbin/ip", "netns", "exec", ns, swarmsight_binary(), "container", "--drone-id",
                               std::to_string(id), "--config", config},
                              {}, dir_ + "/drone_" + std::to_string(id) + ".log");
    ids_.push_back(id);
    return index_[id];
  }
  void split(bool on) {
    const std::string nft = "ip netns exec " + a_ + " nft ";
    if (on) {
      for (const std::string c :
           {"add table inet split", "'add chain inet split in { type filter hook input priority 0; }'",
            "'add chain inet split out { type filter hook output priority 0; }'",
            "add rule inet split in ip saddr 10.199.0.2 drop", "add rule inet split out ip daddr 10.199.0.2 drop"})
        ASSERT_EQ(sh(nft + c), 0) << nft << c;
    } else {
      ASSERT_EQ(sh("ip netns exec " + a_ + " nft delete table inet split"), 0);
    }
  }
  /// Leaders (id -> newest term) announcing in the window since `from`.
  std::map<uint32_t, uint64_t> announcing_since(Clock::time_point from) const {
    std::map<uint32_t, uint64_t> out;
    for (const auto& s : leader_->samples())
      if (s.received >= from) out[s.msg.leader_id()] = std::max(out[s.msg.leader_id()], s.msg.term());
    return out;
  }

  std::string a_, b_, h_;
  bool made_ = false;
  int home_ = -1;
  std::unique_ptr<TestParticipant> tp_a_, tp_b_;
  std::unique_ptr<World> world_a_, world_b_;
};

TEST_F(Partition, TwoLeadersDuringTheSplitOneAfterHealingSurvivorKeepsItsFilter) {
  // Each side's containers on its own address, peers on all three.
  const std::string cfg_a = write_config("a.yaml", swarm_config(0, 1, dds("10.199.0.1")));
  const std::string cfg_b = write_config("b.yaml", swarm_config(0, 1, dds("10.199.0.2")));
  runtime::DdsConfig h;
  h.interfaces = {"10.199.0.3"};
  h.initial_peers = {"10.199.0.1", "10.199.0.2", "10.199.0.3"};
  observer_ = std::make_unique<TestParticipant>("observer", h);
  leader_ = std::make_unique<Recorder<LeaderState>>(*observer_, runtime::topics::kLeader,
                                                    runtime::QosPreset::kReliableState);
  drift_ = std::make_unique<Recorder<DriftEstimate>>(*observer_, runtime::topics::kDrift,
                                                     runtime::QosPreset::kReliableState);
  snapshots_ = std::make_unique<Recorder<FilterSnapshot>>(*observer_, runtime::topics::kFilterSnapshot,
                                                          runtime::QosPreset::kSnapshot);
  start_in(a_, 1, cfg_a);
  start_in(a_, 2, cfg_a);
  start_in(b_, 3, cfg_b);
  start_in(b_, 4, cfg_b);
  const auto first = wait_leader(4, 25s);
  ASSERT_TRUE(first) << "no leader of all four across the bridge";
  ASSERT_EQ(first->leader_id(), 1u);
  const uint64_t T = first->term();

  // One world per side, its participant inside that side's namespace.
  runtime::DdsConfig ca = h, cb = h;
  ca.interfaces = {"10.199.0.1"};
  cb.interfaces = {"10.199.0.2"};
  in_netns(a_, [&] { tp_a_ = std::make_unique<TestParticipant>("world_a", ca); });
  in_netns(b_, [&] { tp_b_ = std::make_unique<TestParticipant>("world_b", cb); });
  ASSERT_TRUE(tp_a_ && tp_b_);
  world_a_ = std::make_unique<World>(*tp_a_, std::vector<uint32_t>{1, 2}, 11);
  world_b_ = std::make_unique<World>(*tp_b_, std::vector<uint32_t>{3, 4}, 12);
  world_a_->start();
  world_b_->start();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto s = snapshots_->samples();
        return !s.empty() && s.back().msg.drone_ids().size() == 4 && s.back().msg.counters()[0] > 8;
      },
      20s))
      << "the filter of drone 1 did not get going";

  // ---- split ----
  split(true);
  const auto t_split = Clock::now();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto a = announcing_since(t_split + 3s);
        return a.count(1) && a.count(3) && a.at(3) > T;
      },
      15s))
      << "not two leaders during the split";
  const auto during = announcing_since(t_split + 3s);
  EXPECT_EQ(during.at(1), T) << "side A keeps its leader and term";
  const uint64_t T3 = during.at(3);
  // Both sides fuse their own pair during the split.
  uint64_t b_updates_split = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        uint64_t a = 0, b = 0, b_first = UINT64_MAX;
        for (const auto& s : snapshots_->samples()) {
          if (s.received < t_split) continue;
          if (s.msg.leader_id() == 1) a = std::max<uint64_t>(a, s.msg.counters()[0]);
          if (s.msg.leader_id() == 3) {
            b = std::max<uint64_t>(b, s.msg.counters()[0]);
            b_first = std::min<uint64_t>(b_first, s.msg.counters()[0]);
          }
        }
        b_updates_split = b;
        return b_first != UINT64_MAX && b > b_first + 5 && a > 0;
      },
      15s))
      << "the two sides did not both fuse during the split";

  // ---- heal ----
  split(false);
  const auto t_heal = Clock::now();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto v = leader_->samples();
        return !v.empty() && v.back().received > t_heal && v.back().msg.leader_id() == 3 &&
               v.back().msg.members().size() == 4;
      },
      15s))
      << "no single leader of all four after healing";
  const auto t_one = Clock::now();
  // Exactly one leader: in a window of several announcement periods only drone 3 announces.
  wait_until([&] { return Clock::now() > t_one + 2500ms; }, 3s);
  const auto after = announcing_since(t_one + 500ms);
  ASSERT_EQ(after.size(), 1u) << "more than one leader after healing";
  EXPECT_EQ(after.begin()->first, 3u);
  EXPECT_EQ(after.begin()->second, T3) << "the survivor keeps its term";
  const double heal_s = std::chrono::duration<double>(t_one - t_heal).count();

  // The survivor kept its filter: its term's drift estimates continue without
  // a jump across the heal, its update count never went back, and drone 1's
  // term no longer publishes.
  double worst = 0.0;
  std::optional<DriftEstimate> prev;
  for (const auto& s : drift_->samples()) {
    if (s.msg.leader_term() != T3) continue;
    if (prev)
      for (const auto& x : s.msg.drifts())
        for (const auto& y : prev->drifts())
          if (x.drone_id() == y.drone_id() && x.drone_id() >= 3)
            worst = std::max(worst, std::abs(x.drift().x() - y.drift().x()) + std::abs(x.drift().y() - y.drift().y()));
    prev = s.msg;
  }
  EXPECT_LT(worst, 0.15) << "the survivor's estimate of its own side jumped";
  uint64_t last_b = 0;
  bool monotonic = true;
  for (const auto& s : snapshots_->samples())
    if (s.msg.leader_term() == T3) {
      monotonic = monotonic && s.msg.counters()[0] >= last_b;
      last_b = s.msg.counters()[0];
    }
  EXPECT_TRUE(monotonic) << "the survivor's update count went back (reset or adoption)";
  EXPECT_GE(last_b, b_updates_split);
  for (const auto& s : drift_->samples())
    if (s.received > t_one + 1s) EXPECT_EQ(s.msg.leader_term(), T3) << "a stepped-down leader still publishes drift";
  std::printf("partition: leaders during split {1: term %llu, 3: term %llu}; one leader (3) %.2f s after healing; "
              "survivor's largest drift step %.4f m; survivor updates %llu\n",
              static_cast<unsigned long long>(T), static_cast<unsigned long long>(T3), heal_s, worst,
              static_cast<unsigned long long>(last_b));
}

}  // namespace
}  // namespace swarmsight::testing::net
