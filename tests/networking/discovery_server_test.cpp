// Discovery through Fast DDS Discovery Servers (`dds.discovery: client`):
// a primary and a backup `fast-discovery-server` (Debian fastdds-tools) on
// 127.0.0.1, drone containers (state_publisher hover + swarm_monitor) as
// clients of both. Checked: clients do not find each other before the servers
// run (discovery really goes through them, not through initial peers), they do
// once the servers are up and exchange /swarm/states, and after kill -9 of the
// primary a newly started container still joins through the backup.
//
// The backup is a second plain SERVER (-i 1), not a Fast DDS BACKUP server
// (-b, which persists its database on every change): in the scaling study a
// -b server fell seconds behind at 16 clients and removed live ones for good
// (docs/networking.md, "Discovery Server"). Clients list both servers (primary
// first), so each client is linked to both at once: that is the redundancy,
// as in the Fast DDS documentation's "server redundancy" use case.
#include <signal.h>
#include <unistd.h>

#include "container_test.hpp"
#include "swarm_harness.hpp"

namespace swarmsight::testing::net {
namespace {

using namespace std::chrono_literals;

class DiscoveryServer : public ContainerTest {
 protected:
  void SetUp() override {
    ContainerTest::SetUp();
    // The servers' ports lie in the port block of the DDS domain this test
    // process holds (locked: test_domain.hpp), so no other test's participants
    // or servers use them: 7400 + 250 d is the block, DDS takes +0/+1
    // (multicast) and +10 + 2 p / +11 + 2 p for participant p, and this test
    // starts fewer than 10. (pid-derived ports, 30000 + 2 (pid mod 10000),
    // could land in another running test's domain block.)
    port0_ = 7400 + 250 * unique_domain() + 240;
    port1_ = port0_ + 1;
  }
  size_t start_server(int id, int port, bool backup) {
    const std::string cmd = "cd '" + dir_ + "' && exec /usr/bin/fast-discovery-server -i " + std::to_string(id) +
                            " -l 127.0.0.1 -p " + std::to_string(port) + (backup ? " -b" : "");
    return group_.spawn("server_" + std::to_string(id), {"/bin/sh", "-c", cmd}, {},
                        dir_ + "/server_" + std::to_string(id) + ".log");
  }
  std::string servers() const {
    return "[\"127.0.0.1:" + std::to_string(port0_) + "\", \"127.0.0.1:" + std::to_string(port1_) + "\"]";
  }
  runtime::DdsConfig client_cfg() const {
    runtime::DdsConfig c;
    c.discovery = "client";
    c.discovery_servers = {"127.0.0.1:" + std::to_string(port0_), "127.0.0.1:" + std::to_string(port1_)};
    return c;
  }
  std::string config() const {
    return "container: {leader: off, status_period_s: 0.25}\n"
           "dds: {discovery: client, discovery_servers: " + servers() + "}\n"
           "components:\n"
           "  - component: state_publisher\n"
           "    params: {source: hover, rate_hz: 20}\n"
           "  - component: swarm_monitor\n";
  }
  int port0_ = 0, port1_ = 0;
};

bool heard(const Recorder<DroneState>& r, uint32_t id) {
  for (const auto& s : r.samples())
    if (s.msg.drone_id() == id) return true;
  return false;
}

TEST_F(DiscoveryServer, ClientsDiscoverThroughPrimaryAndBackupAndSurviveThePrimarysDeath) {
  const std::string cfg = write_config("client.yaml", config());
  start_drone(1, cfg);
  start_drone(2, cfg);
  TestParticipant observer("observer", client_cfg());
  Recorder<DroneState> states(observer, runtime::topics::kStates, runtime::QosPreset::kState);
  StatusBoard status(observer);

  // No server yet: nobody finds anybody (an observation window of several
  // announcement periods; simple discovery would find them in ~100 ms).
  EXPECT_FALSE(wait_until([&] { return states.count() > 0; }, 1500ms))
      << "clients discovered each other without a discovery server";

  const size_t primary = start_server(0, port0_, false);
  start_server(1, port1_, false);
  const auto t_servers = Clock::now();
  ASSERT_TRUE(wait_until([&] { return heard(states, 1) && heard(states, 2); }, 15s))
      << "no states through the discovery servers";
  const double t_found = std::chrono::duration<double>(Clock::now() - t_servers).count();
  ASSERT_TRUE(wait_until(
      [&] {
        return status.get(1, "swarm_monitor", "drone_2.received") > 10 &&
               status.get(2, "swarm_monitor", "drone_1.received") > 10;
      },
      10s))
      << "the containers do not hear each other's states";

  group_.signal(primary, SIGKILL);
  const auto t_kill = Clock::now();
  start_drone(3, cfg);
  ASSERT_TRUE(wait_until(
      [&] {
        return heard(states, 3) && status.get(1, "swarm_monitor", "drone_3.received") > 10 &&
               status.get(3, "swarm_monitor", "drone_1.received") > 10 &&
               status.get(3, "swarm_monitor", "drone_2.received") > 10;
      },
      20s))
      << "a container started after the primary's death did not join through the backup";
  const double t_join = std::chrono::duration<double>(Clock::now() - t_kill).count();
  // The old links survive too.
  const uint64_t before = status.get(2, "swarm_monitor", "drone_1.received");
  ASSERT_TRUE(wait_until([&] { return status.get(2, "swarm_monitor", "drone_1.received") > before + 10; }, 5s));
  std::printf("discovery server: states through the servers %.2f s after they started; drone 3 joined via the "
              "backup %.2f s after kill -9 of the primary\n",
              t_found, t_join);
}

}  // namespace
}  // namespace swarmsight::testing::net
