// Discovery of a whole swarm on one host (issue 18): N real containers
// (state_publisher hover at 2 Hz + swarm_monitor) started at once, each told
// the swarm size (`--swarm-size`, as `swarmsight swarm` and `launch` do), must
// all discover each other and hear each other's /swarm/states. Before the
// probing range was sized from the swarm, 16 of 48 containers saw only 32
// peers: Fast DDS probes max_initial_peers_range = 32 participant ids per
// host, and two participants with ids >= 32 never find each other.
//
// Default run: 48 containers (the case); stress: 100.
// Also: a container that knows fewer peers than its swarm size warns on the
// console and on /swarm/status, and says so when the missing peer arrives.
#include <signal.h>

#include <gmock/gmock.h>

#include "container_test.hpp"
#include "swarm_harness.hpp"

namespace swarmsight::testing::net {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

#ifdef NET_STRESS
constexpr int kDrones = 100;
#else
constexpr int kDrones = 48;
#endif

class DiscoveryScaleFixture : public ContainerTest {
 protected:
  std::string config(double grace_s) const {
    return "container: {leader: \"off\", status_period_s: 1.0, ros_discovery_info: false, log_level: debug}\n"
           "dds: {discovery_grace_s: " + std::to_string(grace_s) + "}\n"
           "components:\n"
           "  - component: state_publisher\n"
           "    params: {source: hover, rate_hz: 2}\n"
           "  - component: swarm_monitor\n"
           "    params: {dead_after_s: 5.0}\n";
  }
  size_t start(uint32_t id, const std::string& cfg, int swarm_size) {
    return group_.spawn("drone_" + std::to_string(id),
                        {swarmsight_binary(), "container", "--drone-id", std::to_string(id), "--config", cfg,
                         "--swarm-size", std::to_string(swarm_size)},
                        {}, dir_ + "/drone_" + std::to_string(id) + ".log");
  }
  static runtime::DdsConfig observer_cfg(int swarm_size) {
    runtime::DdsConfig c;
    c.swarm_size = swarm_size;
    return c;
  }
};

// The stress build gets its own suite name: ctest applies labels by test name,
// so one name for both would label the short run `stress` too (and the default
// suite, which excludes stress, would skip it).
#ifdef NET_STRESS
using DiscoveryScaleStress = DiscoveryScaleFixture;
#define DISCOVERY_SCALE_SUITE DiscoveryScaleStress
#else
using DiscoveryScale = DiscoveryScaleFixture;
#define DISCOVERY_SCALE_SUITE DiscoveryScale
#endif

TEST_F(DISCOVERY_SCALE_SUITE, EveryContainerOfALargeSwarmDiscoversAndHearsEveryOther) {
  // The swarm = kDrones containers + this test's observer (a tool participant).
  const int swarm_size = kDrones + 1;
  TestParticipant tp("observer", observer_cfg(swarm_size));
  StatusBoard board(tp);
  const std::string cfg = write_config("drone.yaml", config(30.0));
  const auto t0 = Clock::now();
  for (uint32_t id = 1; id <= kDrones; ++id) start(id, cfg, swarm_size);

  auto complete = [&](uint32_t id) {
    if (board.get(id, "container", "peers_known") < static_cast<uint64_t>(kDrones)) return false;
    for (uint32_t other = 1; other <= kDrones; ++other)
      if (other != id && board.get(id, "swarm_monitor", "drone_" + std::to_string(other) + ".received") == 0)
        return false;
    return true;
  };
  std::vector<uint32_t> missing;
  const bool all = wait_until(
      [&] {
        missing.clear();
        for (uint32_t id = 1; id <= kDrones; ++id)
          if (!complete(id)) missing.push_back(id);
        return missing.empty();
      },
      std::chrono::milliseconds(static_cast<int>(kDrones * 2000)), 250ms);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  std::string who;
  for (uint32_t id : missing)
    who += " drone_" + std::to_string(id) + "(knows " + std::to_string(board.get(id, "container", "peers_known")) + ")";
  ASSERT_TRUE(all) << missing.size() << " of " << kDrones << " containers incomplete:" << who;
  std::printf("[discovery] %d containers: every one knows and hears every other %.1f s after the first spawn\n",
              kDrones, took);
  EXPECT_EQ(board.get(1, "container", "swarm_size"), static_cast<uint64_t>(swarm_size));
  EXPECT_EQ(board.get(1, "container", "peers_expected"), static_cast<uint64_t>(kDrones));

  for (size_t i = 0; i < group_.children().size(); ++i) group_.signal(i, SIGTERM);
  ASSERT_TRUE(group_.wait_all(30s));
  for (uint32_t id = 1; id <= kDrones; ++id) {
    // Every container exits 0: the Fast DDS 2.9 lease race at a mass stop
    // (PDP.cpp:1140, once tolerated here) is worked around since
    // (runtime/discovery_listener.hpp; docs/networking.md).
    EXPECT_EQ(group_.children()[id - 1].exit_code, 0) << log_of(id);
    // The shutdown summary that `swarmsight swarm` prints: complete, no INCOMPLETE mark.
    EXPECT_THAT(log_of(id), HasSubstr("container: discovery knew all " + std::to_string(kDrones) + " peers"))
        << "drone " << id;
  }
}

TEST_F(DISCOVERY_SCALE_SUITE, AContainerShortOfItsSwarmSizeWarnsAndSaysWhenComplete) {
  // Swarm of 4 = 3 containers + the observer; only 2 containers run at first.
  TestParticipant tp("observer", observer_cfg(4));
  StatusBoard board(tp);
  const std::string cfg = write_config("drone.yaml", config(1.0));
  start(1, cfg, 4);
  start(2, cfg, 4);
  ASSERT_TRUE(wait_until([&] { return board.get(1, "container", "discovery_incomplete") == 1; }, 20s))
      << "no discovery_incomplete on /swarm/status\n" << log_of(1);
  EXPECT_EQ(board.get(1, "container", "peers_expected"), 3u);
  EXPECT_TRUE(wait_until([&] { return log_of(1).find("discovery incomplete: knows 2 of 3 peers") != std::string::npos; },
                         10s))
      << log_of(1);

  start(3, cfg, 4);
  EXPECT_TRUE(wait_until([&] { return log_of(1).find("discovery complete: knows all 3 peers") != std::string::npos; },
                         20s))
      << log_of(1);
  EXPECT_TRUE(wait_until([&] { return board.get(1, "container", "peers_known") >= 3; }, 10s));
}

}  // namespace
}  // namespace swarmsight::testing::net
