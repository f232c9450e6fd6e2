// Many containers stopped at once (issue 18, swarm100): in both 0.025×
// swarm100 flights one container of 101 died at the stop in Fast DDS 2.9.1,
// `PDP.cpp:1140 check_remote_participant_liveliness: Assertion 'GUID_t::
// unknown() != remote_participant->m_guid'` (SIGABRT): a remote participant's
// lease timer firing while that participant's "leaving" announcement removed
// it. The workaround is in runtime/discovery_listener.hpp. Here `swarmsight
// swarm` starts N bare containers (a hovering state_publisher, nothing else),
// lets them discover each other, and SIGTERMs them all at once; every
// container must exit 0 (`swarm` exits 1 and names it otherwise).
//
// Default run: 2 rounds of 24 containers (the path, and every exit); stress:
// 12 rounds of 100, with swarm100's discovery settings (20 s lease, 4 s
// announcements), the configuration that reproduced the race
// (docs/networking.md, "Stopping 100 containers at once").
#include <gtest/gtest.h>

#include "container_test.hpp"

namespace swarmsight::testing::net {
namespace {

using namespace std::chrono_literals;

#ifdef NET_STRESS
constexpr int kRounds = 12;
constexpr int kDrones = 100;
constexpr int kDurationS = 30;
#else
constexpr int kRounds = 2;
constexpr int kDrones = 24;
constexpr int kDurationS = 12;
#endif

class StopRaceTest : public ContainerTest {};
#ifdef NET_STRESS
using StopRaceStress = StopRaceTest;
#define STOP_RACE_SUITE StopRaceStress
#else
using StopRace = StopRaceTest;
#define STOP_RACE_SUITE StopRace
#endif

TEST_F(STOP_RACE_SUITE, ContainersSigtermedTogetherAfterDiscoveryAllExitCleanly) {
  const std::string cfg = write_config("bare.yaml",
                                       "container: {log_level: info, leader: \"off\", parameter_services: false}\n"
                                       "dds: {lease_duration_s: 20, announcement_period_s: 4}\n"
                                       "components:\n"
                                       "  - component: state_publisher\n"
                                       "    params: {source: hover, rate_hz: 2}\n");
  for (int round = 0; round < kRounds; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const std::string logs = dir_ + "/round_" + std::to_string(round);
    const size_t s = group_.spawn("swarm_" + std::to_string(round),
                                  {swarmsight_binary(), "swarm", "--config", cfg, "--drones", std::to_string(kDrones),
                                   "--duration", std::to_string(kDurationS), "--log-dir", logs},
                                  {}, dir_ + "/swarm_" + std::to_string(round) + ".log");
    ASSERT_TRUE(group_.wait_all(std::chrono::seconds(kDurationS + 120))) << "the swarm did not end";
    const auto& c = group_.children()[s];
    const std::string out = read_file(c.log_path);
    const auto summary = out.find("Discovery:");
    std::printf("[stop race] round %d: %s\n", round,
                summary == std::string::npos ? "no discovery summary"
                                             : out.substr(summary, out.find('\n', summary) - summary).c_str());
    EXPECT_EQ(c.term_signal, 0);
    EXPECT_EQ(c.exit_code, 0) << "a container did not exit cleanly:\n"
                              << out.substr(out.size() > 4000 ? out.size() - 4000 : 0);
  }
}

}  // namespace
}  // namespace swarmsight::testing::net
