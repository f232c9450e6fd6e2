// SIGTERM at any moment of a container's life exits cleanly (issue 18): in a
// clean-clone CI run one of 48 containers, SIGTERMed after complete
// discovery, died in std::terminate ("terminate called without an active
// exception"). Here small swarms of real `swarmsight container` processes
// (state_publisher, swarm_monitor, leader_election, the discovery watch
// thread via --swarm-size) are stopped at seeded moments from right after the
// spawn (the dynamic loader, static initialisers, participant creation,
// component loading, thread start) to well after discovery, a few at once as
// a launcher does. Every container must end with exit code 0: not killed by a
// signal (SIGTERM's default action before the handler, SIGABRT from
// std::terminate, SIGSEGV) and not exit 1.
//
// The delays are the stimulus (when the signal arrives), not synchronisation.
// Default run: 20 rounds of 3 containers (~30 s); stress: 200 rounds of 4.
#include <signal.h>

#include <random>

#include <gtest/gtest.h>

#include "container_test.hpp"

namespace swarmsight::testing::net {
namespace {

using namespace std::chrono_literals;

#ifdef NET_STRESS
constexpr int kRounds = 200;
constexpr int kPerRound = 4;
#else
constexpr int kRounds = 20;
constexpr int kPerRound = 3;
#endif
constexpr int kStaggerMs = 7;  ///< [ms] between the signals of one round

class ContainerShutdownTest : public ContainerTest {
 protected:
  static std::string config() {
    return "container: {status_period_s: 0.2, ros_discovery_info: false}\n"
           "dds: {discovery_grace_s: 1.0}\n"
           "components:\n"
           "  - component: state_publisher\n"
           "    params: {source: hover, rate_hz: 20}\n"
           "  - component: swarm_monitor\n"
           "  - component: leader_election\n";
  }
};

// The stress build gets its own suite name (ctest labels by test name).
#ifdef NET_STRESS
using ContainerShutdownStress = ContainerShutdownTest;
#define SHUTDOWN_SUITE ContainerShutdownStress
#else
using ContainerShutdown = ContainerShutdownTest;
#define SHUTDOWN_SUITE ContainerShutdown
#endif

TEST_F(SHUTDOWN_SUITE, SigtermAtAnyMomentFromSpawnToSteadyStateExitsWithCodeZero) {
  const std::string cfg = write_config("drone.yaml", config());
  // Delays [ms] after the spawn: the first rounds walk through start-up in
  // fine steps, the rest are drawn (seeded) up to 3 s.
  std::vector<int> delays = {0, 1, 2, 5, 10, 20, 30, 50, 75, 100, 150, 200, 300, 500, 800, 1200, 2000};
  std::mt19937 rng(18);
  std::uniform_int_distribution<int> any(0, 3000);
  while (static_cast<int>(delays.size()) < kRounds) delays.push_back(any(rng));

  std::vector<std::string> failures;
  std::map<std::string, int> ends;  // "exit 0", "killed by signal 15 (...)", ...
  for (int round = 0; round < kRounds; ++round) {
    const size_t first = group_.children().size();
    const std::string swarm = std::to_string(kPerRound);
    for (int k = 0; k < kPerRound; ++k) {
      const uint32_t id = static_cast<uint32_t>(round * kPerRound + k + 1);
      group_.spawn(
          "drone_" + std::to_string(id),
          {swarmsight_binary(), "container", "--drone-id", std::to_string(id), "--config", cfg, "--swarm-size", swarm},
          {}, dir_ + "/drone_" + std::to_string(id) + ".log");
    }
    // Staggered a little within the round: one container is signalled while
    // another is still starting.
    const int delay = delays[static_cast<size_t>(round)];
    for (int k = 0; k < kPerRound; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(k == 0 ? delay : kStaggerMs));
      group_.signal(first + static_cast<size_t>(k), SIGTERM);
    }
    ASSERT_TRUE(group_.wait_all(60s)) << "round " << round << ": a container did not stop within 60 s of SIGTERM";
    for (int k = 0; k < kPerRound; ++k) {
      const auto& c = group_.children()[first + static_cast<size_t>(k)];
      const std::string end = runtime::describe_end(c);
      ++ends[end];
      if (c.term_signal != 0 || c.exit_code != 0)
        failures.push_back(c.name + " (SIGTERM " + std::to_string(delay + kStaggerMs * k) +
                           " ms after its round's spawn): " + end + "\n" + read_file(c.log_path));
    }
  }
  for (const auto& [end, n] : ends) std::printf("[shutdown] %-40s %d\n", end.c_str(), n);
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << kRounds * kPerRound
                                << " containers did not exit cleanly; first:\n"
                                << (failures.empty() ? "" : failures.front());
}

}  // namespace
}  // namespace swarmsight::testing::net
