// Real containers as separate processes on loopback: discovery, exchange,
// clean stop on SIGTERM/SIGINT, and load failures as exit codes.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "component_status.hpp"
#include "container_test.hpp"

namespace swarmsight {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using runtime::ProcessGroup;

class MultiProcess : public testing::ContainerTest {
 protected:
  MultiProcess() : ContainerTest(SWARMSIGHT_FAKE_COMPONENT_DIR) {}
};

TEST_F(MultiProcess, TwoContainersDiscoverEachOtherAndStopCleanlyOnSigterm) {
  const auto cfg = testing::source_dir() + "/config/containers/heartbeat.yaml";
  const size_t a = start_drone(1, cfg);
  const size_t b = start_drone(2, cfg);

  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, runtime::QosPreset::kState);
  ASSERT_TRUE(states.wait_for(
      [](const auto& v) {
        std::set<uint32_t> ids;
        for (const auto& s : v) ids.insert(s.drone_id());
        return ids.count(1) && ids.count(2);
      },
      15s))
      << "no states from both containers";
  // Each container must have heard the other, not just the probe: wait for
  // their monitors to report it on /swarm/status.
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus,
                                                               runtime::QosPreset::kStatus);
  auto heard = [](const std::vector<swarmsight_msgs::msg::ComponentStatus>& v, uint32_t who, uint32_t whom) {
    for (const auto& s : v) {
      if (s.drone_id() != who || s.component_name() != "swarm_monitor") continue;
      for (size_t i = 0; i < s.counter_names().size(); ++i)
        if (s.counter_names()[i] == "drone_" + std::to_string(whom) + ".received" && s.counter_values()[i] > 0)
          return true;
    }
    return false;
  };
  ASSERT_TRUE(status.wait_for([&](const auto& v) { return heard(v, 1, 2) && heard(v, 2, 1); }, 15s))
      << "the containers did not hear each other";
  // Each port's matched endpoints go out with the counters: drone 1's monitor
  // has matched both state publishers, and drone 1's state publisher the
  // readers of both monitors (and the probe's).
  auto matched = [](const std::vector<swarmsight_msgs::msg::ComponentStatus>& v, const std::string& comp,
                    const std::string& key, uint64_t want) {
    for (const auto& s : v) {
      if (s.drone_id() != 1 || s.component_name() != comp) continue;
      for (size_t i = 0; i < s.counter_names().size(); ++i)
        if (s.counter_names()[i] == key && s.counter_values()[i] >= want) return true;
    }
    return false;
  };
  EXPECT_TRUE(status.wait_for(
      [&](const auto& v) {
        return matched(v, "swarm_monitor", "matched_writers:/swarm/states", 2) &&
               matched(v, "state_publisher", "matched_readers:/swarm/states", 3);
      },
      15s))
      << "no matched_* counts on /swarm/status";

  const auto t0 = std::chrono::steady_clock::now();
  group_.signal(a, SIGTERM);
  group_.signal(b, SIGTERM);
  ASSERT_TRUE(group_.wait_all(5s));
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(stop_s, 2.0) << "containers must stop within 2 s of SIGTERM";
  EXPECT_EQ(group_.children()[a].exit_code, 0) << log_of(1);
  EXPECT_EQ(group_.children()[b].exit_code, 0) << log_of(2);
  EXPECT_THAT(log_of(1), HasSubstr("summary drone_1 swarm_monitor: 1 peer(s); drone_2"));
  EXPECT_THAT(log_of(2), HasSubstr("summary drone_2 swarm_monitor: 1 peer(s); drone_1"));
  EXPECT_THAT(log_of(1), HasSubstr("stopped on SIGTERM"));
}

// status_heartbeat_s (issue 18's radio budget): a status that is news goes
// out at the next look, one that is not waits for the heartbeat. With a
// heartbeat far beyond the test, everything seen after the first statuses
// was sent as news: the election's result must be among it, and a component
// whose counters only grow must fall silent.
TEST_F(MultiProcess, StatusHeartbeatSendsNewsAtOnceAndHoldsTheRest) {
  const auto cfg =
      write_config("throttled.yaml",
                   "container: {leader: election, status_period_s: 0.2, status_heartbeat_s: 300}\n"
                   "dds: {domain_id: 0, transport: udp, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
                   "components:\n"
                   "  - component: state_publisher\n"
                   "    params: {source: hover, rate_hz: 20}\n"
                   "  - component: leader_election\n");
  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus,
                                                               runtime::QosPreset::kStatus);
  start_drone(4, cfg);
  auto of = [](const std::vector<swarmsight_msgs::msg::ComponentStatus>& v, const std::string& comp) {
    std::vector<swarmsight_msgs::msg::ComponentStatus> out;
    for (const auto& s : v)
      if (s.component_name() == comp) out.push_back(s);
    return out;
  };
  // The drone alone elects itself after the start-up grace (1 s): a change of
  // levels (has_leader, is_leader, term), so news, long before the heartbeat.
  ASSERT_TRUE(status.wait_for(
      [&](const auto& v) {
        return testing::status_counter(of(v, "leader_election"), "leader_election", "is_leader") == 1;
      },
      20s))
      << testing::describe_status(status.samples(), "leader_election") << "\n"
      << log_of(4);
  // state_publisher's `published` grows at 20 Hz: news at its first status
  // and when it started growing (the second), then nothing until the
  // heartbeat. Over a 3 s window (15 looks at 0.2 s; without the throttle 15
  // statuses) at most one more may come (a look that saw no new state).
  ASSERT_TRUE(status.wait_for([&](const auto& v) { return of(v, "state_publisher").size() >= 2; }, 10s)) << log_of(4);
  const size_t before = of(status.samples(), "state_publisher").size();
  // An observation window, not a synchronisation: it ends early only if the tally turns out to be news.
  const bool chatty = status.wait_for([&](const auto& v) { return of(v, "state_publisher").size() > before + 1; }, 3s);
  EXPECT_FALSE(chatty) << of(status.samples(), "state_publisher").size() - before
                       << " statuses of a steadily growing tally within 3 s";
}

TEST_F(MultiProcess, SigintStopsCleanlyToo) {
  const size_t a = start_drone(3, testing::source_dir() + "/config/containers/heartbeat.yaml");
  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, runtime::QosPreset::kState);
  ASSERT_TRUE(states.wait_for([](const auto& v) { return !v.empty(); }, 15s));
  group_.signal(a, SIGINT);
  ASSERT_TRUE(group_.wait_all(3s));
  EXPECT_EQ(group_.children()[a].exit_code, 0);
  EXPECT_THAT(log_of(3), HasSubstr("stopped on SIGINT"));
}

// A launcher that is SIGKILLed cannot stop its containers; they must notice
// (PR_SET_PDEATHSIG through SWARMSIGHT_PARENT_PID) and stop on their own.
TEST_F(MultiProcess, ContainersStopWhenTheirLauncherIsKilled) {
  const size_t launcher =
      group_.spawn("swarm", {testing::swarmsight_binary(), "swarm", "--config",
                             testing::source_dir() + "/config/containers/heartbeat.yaml", "--drones", "1",
                             "--first-id", "7", "--duration", "120", "--log-dir", dir_ + "/swarm_logs"},
                   {}, dir_ + "/swarm.log");
  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, runtime::QosPreset::kState);
  ASSERT_TRUE(states.wait_for([](const auto& v) { return !v.empty(); }, 15s)) << "the swarm's container never ran";
  // The container is the launcher's child: find it in /proc.
  const pid_t parent = group_.children()[launcher].pid;
  pid_t child = -1;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) child = static_cast<pid_t>(std::stol(name));
  }
  ASSERT_GT(child, 0) << "no child of the launcher found";
  group_.signal(launcher, SIGKILL);
  ASSERT_TRUE(group_.wait_all(5s));
  // The orphan is reparented (not our child): poll /proc until it is gone
  // (or a zombie, if this environment's init does not reap).
  auto alive = [child] {
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string line;
    if (!std::getline(stat, line)) return false;
    const auto close = line.rfind(')');
    return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
  };
  EXPECT_TRUE(testing::wait_until([&] { return !alive(); }, 5s)) << "container " << child << " survived its launcher";
  if (alive()) kill(child, SIGKILL);  // never leave it behind
  // It stopped cleanly on the SIGTERM the kernel sent for the dead launcher.
  EXPECT_TRUE(testing::wait_until(
      [&] { return testing::read_file(dir_ + "/swarm_logs/drone_7.log").find("stopped on SIGTERM") != std::string::npos; },
      2s))
      << testing::read_file(dir_ + "/swarm_logs/drone_7.log");
}

TEST_F(MultiProcess, ComponentThatThrowsMakesTheContainerExitNonZeroWithItsName) {
  const auto cfg = write_config("bad.yaml", "components:\n  - component: fake_throwing\n");
  const size_t a = start_drone(4, cfg);
  ASSERT_TRUE(group_.wait_all(10s)) << "container hung on a load error";
  EXPECT_EQ(group_.children()[a].exit_code, 2);
  EXPECT_EQ(group_.children()[a].term_signal, 0) << "must not crash";
  EXPECT_THAT(log_of(4), HasSubstr("component 'fake_throwing' (fake_throwing): constructor failed: fake failure"));
}

TEST_F(MultiProcess, MalformedConfigExitsWithTwoAndNamesTheKey) {
  const auto cfg = write_config("typo.yaml", "components:\n  - component: state_publisher\n    parms: {}\n");
  const size_t a = start_drone(5, cfg);
  ASSERT_TRUE(group_.wait_all(10s));
  EXPECT_EQ(group_.children()[a].exit_code, 2);
  EXPECT_THAT(log_of(5), HasSubstr("components[0]: unknown key 'parms'"));
}

TEST_F(MultiProcess, ContinueModeRunsTheRemainingComponents) {
  const auto cfg = write_config("cont.yaml",
                                "container: {on_load_error: continue}\n"
                                "components:\n  - component: fake_throwing\n"
                                "  - component: state_publisher\n    params: {source: hover}\n");
  start_drone(6, cfg);
  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, runtime::QosPreset::kState);
  EXPECT_TRUE(states.wait_for([](const auto& v) { return !v.empty() && v.back().drone_id() == 6; }, 15s));
  group_.stop_all(3s);
  EXPECT_EQ(group_.children()[0].exit_code, 0);
  EXPECT_THAT(log_of(6), HasSubstr("continuing without it"));
}

TEST_F(MultiProcess, SimTimeContainerStampsWithTheClockItHears) {
  const auto cfg = write_config("sim.yaml",
                                "container: {use_sim_time: true}\n"
                                "components:\n  - component: state_publisher\n    params: {source: hover, rate_hz: 50}\n");
  start_drone(7, cfg);
  testing::TestParticipant tp;
  testing::Injector<rosgraph_msgs::msg::Clock> clock(tp, runtime::topics::kClock, runtime::QosPreset::kClock);
  testing::Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, runtime::QosPreset::kState);
  ASSERT_TRUE(testing::wait_until([&] { return clock.matched() > 0; }, 15s));
  // Sim-time timers wait for the first /clock: nothing is published before it.
  EXPECT_TRUE(states.samples().empty());
  double t = 1000.0;
  ASSERT_TRUE(states.wait_for(
      [&](const auto& v) {
        rosgraph_msgs::msg::Clock c;
        c.clock(runtime::to_msg_time(t += 0.01));
        clock.publish(c);
        return v.size() >= 3;
      },
      15s));
  for (const auto& s : states.samples()) {
    const double stamp = runtime::from_msg_time(s.header().stamp());
    EXPECT_GE(stamp, 1000.0);
    EXPECT_LE(stamp, t + 1e-6);
  }
}

}  // namespace
}  // namespace swarmsight
